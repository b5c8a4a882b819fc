"""Final scores per method (rliable style): the IQM over seeds of the normalised final return
and of the normalised AUC with 95 % CIs, and the probability that the imitation
methods improve on the baseline, with its CI (Agarwal et al. 2021, Figs 1 and 8)."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import pandas as pd

from auvpaper.config import AGENTS, Roles
from auvpaper.eval.stats import Bootstrap, estimate, probability_of_improvement
from auvpaper.eval.summary import normalised_units
from auvpaper.plots.style import apply_style, method_colour, method_label, save_figure

SCORES = (("normalised_final", "final return / expert"), ("auc_normalised", "AUC / expert"))


def _interval(ax, y: float, low: float, point: float, high: float, colour: str) -> None:
    """A point with its CI as a horizontal bar (a zero-width CI still shows as a dot)."""
    ax.plot([low, high], [y, y], color=colour, lw=6, alpha=0.45, solid_capstyle="butt")
    ax.plot([point], [y], marker="|", color="k", ms=14, mew=2)


def plot_scores(training: pd.DataFrame, roles: Roles, methods: list[str],
                path: str | os.PathLike, settings: Bootstrap, statistic: str = "iqm") -> None:
    """Top: per agent and score, each method's ``statistic`` over seeds with its 95 % CI;
    bottom: P(improvement) of the imitation methods over the baseline (and over the ablation)."""
    apply_style()
    fig = plt.figure(figsize=(15, 0.4 * len(methods) + 6.5))
    grid = fig.add_gridspec(2, 4, height_ratios=[len(methods), 8], hspace=0.45)
    order = list(reversed(methods))
    for j, (agent, (column, label)) in enumerate([(a, s) for s in SCORES for a in AGENTS]):
        ax = fig.add_subplot(grid[0, j])
        for y, m in enumerate(order):
            t = training[(training.method == m) & (training.agent == agent)]
            e = estimate(t[column], settings, statistic, normalised_units(t))
            _interval(ax, y, e.low, e.point, e.high, method_colour(m))
        ax.axvline(1.0, color="grey", ls=":", lw=1)
        ax.set_yticks(range(len(order)), [method_label(m) for m in order] if j == 0 else [])
        ax.set_ylim(-0.6, len(order) - 0.4)
        ax.set_title(f"{agent}\n{label}", fontsize=10)
        ax.set_xlabel(f"{statistic.upper()} (95 % CI)")
    ax = fig.add_subplot(grid[1, 1:3])
    pairs = [(roles.imitation_optimal, roles.baseline),
             (roles.imitation_suboptimal, roles.baseline),
             (roles.imitation_optimal, roles.ablation)]
    labels = []
    for a, b in pairs:
        for agent in AGENTS:
            for column, label in SCORES:
                ta = training[(training.method == a) & (training.agent == agent)]
                tb = training[(training.method == b) & (training.agent == agent)]
                p = probability_of_improvement(ta[column], tb[column], settings,
                                               normalised_units(ta), normalised_units(tb),
                                               ta.seed, tb.seed)
                _interval(ax, len(labels), p.low, p.point, p.high, method_colour(a))
                labels.append(f"{method_label(a)} > {method_label(b)}: {agent}, {label}")
    ax.axvline(0.5, color="grey", ls=":", lw=1)
    ax.set_xlim(-0.02, 1.02)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_title("probability of improvement P(X > Y) over seeds (95 % CI)", fontsize=10)
    ax.set_xlabel("probability")
    seeds = training.seed.nunique()
    fig.suptitle(f"Final normalised scores over {seeds} seeds: {statistic.upper()} with 95 % "
                 "CIs; probability of improvement", y=0.98)
    save_figure(fig, path)
