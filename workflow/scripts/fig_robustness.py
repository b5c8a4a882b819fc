"""Rule fig_robustness: a panel per sweep, success rate against the value per method."""

from pathlib import Path

import pandas as pd

from auvpaper.io import redirect_output
from auvpaper.plots.robustness import plot_robustness

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    tables = {Path(f).stem: pd.read_csv(f) for f in snakemake.input.tables}  # noqa: F821
    tables = {name: tables[name] for name in snakemake.params.sweeps}  # noqa: F821
    plot_robustness(tables, snakemake.params.labels, snakemake.output.png)  # noqa: F821
