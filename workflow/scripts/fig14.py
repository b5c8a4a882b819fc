"""Rule fig14: tracking error over time per communication delay.

Inputs: ``example``, ``steps``, ``episodes`` (results/delay/*.csv). Param: ``method``
(delay_sweep.method, for the title).
"""

import pandas as pd

from auvpaper.io import redirect_output
from auvpaper.plots.delay import plot_delay

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    i = snakemake.input  # noqa: F821
    frames = [pd.read_csv(p) for p in (i.example, i.steps, i.episodes)]
    for path in snakemake.output:  # noqa: F821
        plot_delay(*frames, path, snakemake.params.method)  # noqa: F821
