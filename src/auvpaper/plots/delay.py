"""Fig 14: the follower's tracking error e_t (Eq. 22) over time for each communication delay."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import pandas as pd

from auvpaper.plots.style import apply_style, method_label, save_figure


def plot_delay(example: pd.DataFrame, steps: pd.DataFrame, episodes: pd.DataFrame,
               path: str | os.PathLike, method: str) -> None:
    """(a) one episode and (b) every episode's e_t over time per delay, for ``method``."""
    apply_style()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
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
    ax_a.set_ylabel("tracking error e_t (Eq. 22)")
    fig.suptitle(f"Follower tracking error with communication delay ({method_label(method)})",
                 y=1.02)
    fig.tight_layout()
    save_figure(fig, path)
