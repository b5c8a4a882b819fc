"""Rule fig_columns: success against column length and the error per position; the longest
column's trajectories in the continuous and dense-closure tasks, for the compared methods."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.columns import plot_column_trajectories, plot_columns
from auvpaper.plots.episodes import read_examples

with job_config(snakemake) as config:
    plot_columns(pd.read_csv(snakemake.input.table), snakemake.output.png)
    roles = config.roles
    methods = [roles.imitation_optimal, roles.baseline]
    plot_column_trajectories(config, read_examples(snakemake.input.examples), methods,
                             snakemake.output.trajectories)
