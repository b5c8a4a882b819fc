"""Rule fig14: tracking error over time per communication delay, and C10's per-seed slopes.

Inputs: ``example``, ``steps``, ``episodes`` (results/delay/*.csv). Config:
``delay_sweep.method`` (for the title), ``claims.statistic`` and ``claims.bootstrap`` (the
slopes' interval, as the claims compute it).
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_replicates
from auvpaper.plots.delay import plot_delay

with job_config(snakemake) as config:
    i, claims = snakemake.input, config.claims
    frames = [pd.read_csv(f) for f in (i.example, i.steps, i.episodes)]
    for path in snakemake.output:
        plot_delay(*frames, path, config.delay_sweep.method, claims.bootstrap, claims.statistic,
                   lambda m, seeds: run_replicates(config, m, seeds))
