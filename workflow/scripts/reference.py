"""Rule reference: the run's per-run values of Table 3 and the claims, with the CPU, commit and
date it ran on (results/reference.json), for ``auvpaper compare`` (auvpaper.eval.reference).

Inputs: ``table3``, ``evaluation``, ``claims``, ``parts``. Config: ``experts.seeds``,
``runs.seeds`` (the design, recorded)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import datetime

import pandas as pd

from auvpaper.data.demos import git_commit
from auvpaper.eval.reference import reference_data, write_reference
from auvpaper.pipeline.provenance import cpu_kind
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    i = snakemake.input
    about = {"cpu": cpu_kind(), "commit": git_commit()[:7],
             "date": datetime.date.today().isoformat(),
             "experts": [int(s) for s in config.experts.seeds],
             "seeds": [int(s) for s in config.runs.seeds]}
    data = reference_data(*(pd.read_csv(f) for f in (i.table3, i.evaluation, i.claims, i.parts)),
                          about)
    write_reference(data, snakemake.output.json)
    print(f"{len(data['table3'])} Table 3 cells, {len(data['claims'])} claims; {about}")
