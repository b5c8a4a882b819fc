"""Rule fig_robustness: a panel per sweep, success rate against the value per method."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.sweeps import axis_label
from auvpaper.plots.robustness import plot_robustness

with job_config(snakemake) as config:
    sweeps = config.robustness.sweeps
    tables = {Path(f).stem: pd.read_csv(f) for f in snakemake.input.tables}
    plot_robustness({name: tables[name] for name in sweeps},
                    {name: axis_label(s) for name, s in sweeps.items()}, snakemake.output.png)
