"""Rule fig_layouts: success against difficulty, a panel per family; example layouts with the
trajectories of MAGAIL-optimal and IPPO (``auvpaper.plots.layouts``)."""

from pathlib import Path

import pandas as pd

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.plots.episodes import read_examples
from auvpaper.plots.layouts import plot_layout_examples, plot_layouts

with redirect_output(snakemake.log[0]):
    config = from_dict(snakemake.config, source="snakemake config")
    plot_layouts({Path(f).stem: pd.read_csv(f) for f in snakemake.input.tables},
                 snakemake.output.png)
    examples = [e for f in snakemake.input.examples for e in read_examples(f)]
    roles = config.roles
    plot_layout_examples(config, examples, [roles.imitation_optimal, roles.baseline],
                         snakemake.output.examples)
