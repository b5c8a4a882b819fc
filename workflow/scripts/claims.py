"""Rule claims: the paper's claims C1-C11 with intervals, verdicts and the replication check.

Inputs: ``training`` (results/summary/training.csv), ``evaluation`` (results/eval/summary.csv),
``delays`` (results/delay/episodes.csv), ``selections`` (every expert replicate's
selection.csv, in experts.seeds order), ``experts`` (results/summary/experts.csv, the
replicates' spread, shown in the markdown). Config: ``roles``, ``methods``, ``claims``,
``experts.seeds``, ``delay_sweep.method``.
Outputs: ``csv`` (one row per claim), ``md``, ``parts`` (one row per claim part and subset).
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.eval.claims import CLAIMS
from auvpaper.eval.verdicts import Study, claims_tables
from auvpaper.io import write_csv, write_text
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import claims_markdown

with job_config(snakemake) as config:
    i, out = snakemake.input, snakemake.output
    selections = {k: pd.read_csv(f)
                  for k, f in zip(config.experts.seeds, i.selections, strict=True)}
    demos = {m: v.demos for m, v in config.methods.items() if v.demos}
    study = Study(pd.read_csv(i.training), pd.read_csv(i.evaluation), pd.read_csv(i.delays),
                  selections, config.roles, demos, config.delay_sweep.method, config.claims)
    table, parts = claims_tables(CLAIMS, study)
    for frame, path in ((table, out.csv), (parts, out.parts)):
        write_csv(frame, path)
    write_text(out.md, claims_markdown(table, config.claims, pd.read_csv(i.experts)))
    print(table[["claim", "verdict", "verdicts_replication", "stable", "replicates_agree"]])
