"""Fig 14: the follower's tracking error e_t (Eq. 22) over time for each communication delay,
and claim C10's statistic: the per-seed slope of the mean e_t against the delay."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from auvpaper.eval.claims import delay_slopes
from auvpaper.eval.stats import Bootstrap, estimate
from auvpaper.plots.style import apply_style, method_colour, method_label, save_figure

E_T = "e_t (Eq. 22, dimensionless)"
SLOPE_TITLE = "(c) claim C10: growth of e_t with delay, per seed"


def _slope_panel(ax, episodes: pd.DataFrame, method: str, settings: Bootstrap,
                 statistic: str, replicates=None) -> None:
    """Per-seed slopes (points), their mean and IQM (lines) and the CI of
    ``statistic`` (band): the numbers claim C10 is judged on (``auvpaper.eval.claims``)."""
    slopes = delay_slopes(episodes).sort_values("seed")
    groups = replicates(method, slopes.seed) if replicates is not None else None
    e = estimate(slopes.value, settings, statistic, groups)
    colour = method_colour(method)
    x = np.arange(len(slopes))
    if np.isfinite(e.low):
        ax.axhspan(e.low, e.high, color=colour, alpha=0.15, lw=0,
                   label=f"{100 * settings.confidence:.0f} % CI of the "
                         f"{statistic.upper()}" + (" (over experts)" if groups is not None
                                                   and np.unique(groups).size > 1 else "")
                         + f": [{e.low:.2g}, {e.high:.2g}] 1/s")
    ax.axhline(e.mean, color="k", lw=1.2, ls="--", label=f"mean {e.mean:.2g} 1/s")
    ax.axhline(e.iqm, color=colour, lw=1.6, label=f"IQM {e.iqm:.2g} 1/s")
    ax.axhline(0.0, color="grey", lw=1, ls=":", label="no growth (C10 needs > 0)")
    ax.plot(x, slopes.value, "o", color=colour, ms=6, mec="k", mew=0.6, label="one seed",
            zorder=3)
    ax.set_xticks(x, [str(int(s)) for s in slopes.seed])
    ax.set_xlim(-0.6, len(slopes) - 0.4)
    ax.set_xlabel("seed")
    ax.set_ylabel("slope of mean e_t against delay (1/s)")
    ax.set_title(SLOPE_TITLE)
    # below the axes: the legend never covers a seed's point
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2,
              frameon=False)


def plot_delay(example: pd.DataFrame, steps: pd.DataFrame, episodes: pd.DataFrame,
               path: str | os.PathLike, method: str, settings: Bootstrap,
               statistic: str = "iqm", replicates=None) -> None:
    """(a) one episode and (b) every episode's e_t over time per delay, for ``method``; (c) the
    per-seed slope of the mean e_t against the delay with its ``statistic`` and CI
    (``settings`` and ``statistic``: config claims.bootstrap and claims.statistic), as claim C10
    judges it; ``replicates(method, seeds)``: each seed's expert replicate, as there)."""
    apply_style()
    fig = plt.figure(figsize=(17, 4.6))
    outer = fig.add_gridspec(1, 2, width_ratios=[2, 0.85], wspace=0.17)
    left = outer[0].subgridspec(1, 2, wspace=0.05)
    ax_a = fig.add_subplot(left[0])
    ax_b = fig.add_subplot(left[1], sharey=ax_a)
    ax_c = fig.add_subplot(outer[1])
    colours = plt.get_cmap("viridis")
    delays = sorted(example.delay_s.unique())
    for i, delay in enumerate(delays):
        c = colours(i / max(1, len(delays) - 1))
        e = example[example.delay_s == delay]
        ok = episodes[episodes.delay_s == delay].success.mean()
        ax_a.plot(e.time_s, e.tracking_error, color=c, lw=1.2, label=f"{delay:g} s delay")
        s = steps[(steps.delay_s == delay) & (steps.episodes >= 10)]
        ax_b.plot(s.time_s, s["mean"], color=c, lw=1.4,
                  label=f"{delay:g} s (success {100 * ok:.0f} %)")
        ax_b.fill_between(s.time_s, s.q25, s.q75, color=c, alpha=0.15, lw=0)
    ax_a.set_title("(a) one episode (episode 0, first seed)")
    ax_b.set_title("(b) all episodes and seeds: mean, quartile band")
    for ax in (ax_a, ax_b):
        ax.set_xlabel("time (s)")
        ax.legend(fontsize=8)
    ax_a.set_ylabel(f"tracking error {E_T}")
    ax_b.tick_params(labelleft=False)
    _slope_panel(ax_c, episodes, method, settings, statistic, replicates)
    fig.suptitle(f"Follower tracking error with communication delay ({method_label(method)})",
                 y=1.02)
    save_figure(fig, path)
