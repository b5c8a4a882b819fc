"""Rule reference: the run's per-run values of Table 3 and the claims, with the CPU, commit and
date it ran on (results/reference.json), for ``auvpaper compare`` (auvpaper.eval.reference).

Inputs: ``table3``, ``evaluation`` (its folder's traces name the commit and date the episodes
were played at), ``claims``, ``parts``. Config: ``experts.seeds``, ``runs.seeds`` (the design,
recorded)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.eval.reference import reference_data, run_about, write_reference
from auvpaper.pipeline.provenance import cpu_kind
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    i = snakemake.input
    about = run_about(Path(i.evaluation).parent, cpu_kind(), config.experts.seeds,
                      config.runs.seeds)
    data = reference_data(*(pd.read_csv(f) for f in (i.table3, i.evaluation, i.claims, i.parts)),
                          about)
    write_reference(data, snakemake.output.json)
    print(f"{len(data['table3'])} Table 3 cells, {len(data['claims'])} claims; {about}")
