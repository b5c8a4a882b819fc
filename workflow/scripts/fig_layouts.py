"""Rule fig_layouts: success against difficulty, a panel per family; example layouts with the
trajectories of MAGAIL-optimal and IPPO (``auvpaper.plots.layouts``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.episodes import read_examples
from auvpaper.plots.layouts import plot_layout_examples, plot_layouts

with job_config(snakemake) as config:
    plot_layouts({Path(f).stem: pd.read_csv(f) for f in snakemake.input.tables},
                 snakemake.output.png)
    examples = [e for f in snakemake.input.examples for e in read_examples(f)]
    roles = config.roles
    plot_layout_examples(config, examples, [roles.imitation_optimal, roles.baseline],
                         snakemake.output.examples)
