"""Rule fig14: tracking error over time per communication delay, and C10's per-seed slopes.

Inputs: ``example``, ``steps``, ``episodes`` (results/delay/*.csv). Params: ``method``
(delay_sweep.method, for the title), ``statistic`` and ``bootstrap`` (claims.statistic and
claims.bootstrap: the slopes' interval, as the claims compute it).
"""

import pandas as pd

from auvpaper.config import Bootstrap
from auvpaper.io import redirect_output
from auvpaper.plots.delay import plot_delay

with redirect_output(snakemake.log[0]):
    i, p = snakemake.input, snakemake.params
    frames = [pd.read_csv(f) for f in (i.example, i.steps, i.episodes)]
    for path in snakemake.output:
        plot_delay(*frames, path, p.method, Bootstrap(**p.bootstrap), p.statistic)
