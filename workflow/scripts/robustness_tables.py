"""Rule robustness_tables: a table per sweep (method x task x value, bootstrap CIs over seeds),
the summary (per method and sweep: nominal, mean and worst case) and which method degrades less
per sweep (MAGAIL against the IPPO baselines), from the world tables."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.eval.robustness import degradation, write_tables
from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    worlds = {Path(f).stem: pd.read_csv(f) for f in snakemake.input.worlds}
    outputs = {Path(f).stem: f for f in snakemake.output.tables}
    write_tables(config, worlds, outputs, snakemake.output.summary)
    print(pd.read_csv(snakemake.output.summary).to_string())
    degrades = degradation(config, worlds)
    write_csv(degrades, snakemake.output.degradation)
    print(degrades.to_string())
