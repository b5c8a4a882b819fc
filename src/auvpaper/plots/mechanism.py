"""The hypothesis study's figure (``auvpaper.eval.mechanism``): per level, MAGAIL-optimal's and
IPPO's dense-closure success, and the gap between them against the paper's 53 points."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.eval.mechanism import PAPER_GAP, TASK
from auvpaper.eval.table3 import PAPER_TABLE3
from auvpaper.plots.style import apply_style, method_colour, method_label, save_figure


def _bars(ax, y, point, low, high, colour, label, offset=0.0):
    err = np.vstack([point - low, high - point])
    ax.errorbar(point, y + offset, xerr=np.nan_to_num(err), fmt="o", color=colour, ms=5,
                capsize=3, lw=1.3, label=label)


def plot_mechanism(config: Config, table: pd.DataFrame, path: str | os.PathLike) -> None:
    """(a) success of the two methods per level with 95 % CIs, the paper's cells marked;
    (b) the gap MAGAIL - IPPO per level with its CI, the paper's gap and the rule's bound."""
    apply_style()
    a, b = config.roles.imitation_optimal, config.roles.baseline
    y = np.arange(len(table))[::-1]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11.0, 0.55 * len(table) + 2.2), sharey=True)
    _bars(ax1, y, table.magail, table.magail_low, table.magail_high, method_colour(a),
          method_label(a), 0.12)
    _bars(ax1, y, table.ippo, table.ippo_low, table.ippo_high, method_colour(b),
          method_label(b), -0.12)
    for key, colour in (("MAGAIL", method_colour(a)), ("IPPO", method_colour(b))):
        v = PAPER_TABLE3[(TASK, key)]
        ax1.axvline(v, color=colour, ls=":", lw=1.2)
        ax1.text(v, 1.0, f"paper {key} {100 * v:.0f} %", color=colour, fontsize=8,
                 rotation=90, va="top", ha="right", transform=ax1.get_xaxis_transform())
    ax1.set_xlim(-0.02, 1.02)
    ax1.set_xlabel("dense-closure success rate (mean over seeds, 95 % CI)")
    ax1.set_yticks(y, [f"{r.level}{' (retrained)' if r.retrained else ''}\n{r.what}"
                       for r in table.itertuples()], fontsize=8)
    ax1.legend(loc="lower left", fontsize=8)
    ax1.set_title("(a) success per hypothesis level", loc="left")
    colours = ["#2a9d5c" if r else "0.35" for r in table.reproduces]
    for yy, r, c in zip(y, table.itertuples(), colours, strict=True):
        _bars(ax2, np.array([yy]), np.array([100 * r.gap]), np.array([100 * r.gap_low]),
              np.array([100 * r.gap_high]), c, None)
    ax2.axvline(100 * PAPER_GAP, color="k", ls=":", lw=1.2)
    ax2.text(100 * PAPER_GAP, 1.0, f"paper {100 * PAPER_GAP:.0f} points", fontsize=8,
             rotation=90, va="top", ha="right", transform=ax2.get_xaxis_transform())
    bound = 100 * config.mechanism.reproduces.gap_low_min
    ax2.axvline(bound, color="#2a9d5c", ls="--", lw=1.0)
    ax2.text(bound, 0.0, f" rule: lower bound > {bound:.0f}", fontsize=8, color="#2a9d5c",
             va="bottom", transform=ax2.get_xaxis_transform())
    ax2.axvline(0, color="0.6", lw=0.8)
    ax2.set_xlabel(f"gap {method_label(a)} − {method_label(b)} (points, 95 % CI)")
    ax2.set_title("(b) the gap; green: the level reproduces the paper's pattern", loc="left")
    save_figure(fig, path)


def plot_seeds(config: Config, seeds: pd.DataFrame, path: str | os.PathLike) -> None:
    """Hypothesis 1: every seed's dense-closure success, IPPO's in one column and MAGAIL's by
    the expert replicate it imitates, each expert's own success marked, the paper's cells as
    lines."""
    apply_style()
    a, b = config.roles.imitation_optimal, config.roles.baseline
    ippo, magail = seeds[seeds.method == b], seeds[seeds.method == a]
    replicates = sorted(int(k) for k in magail.expert.unique())
    fig, ax = plt.subplots(figsize=(0.75 * (len(replicates) + 1) + 4.0, 4.2))
    rng = np.random.default_rng(0)  # horizontal jitter only
    ax.scatter(rng.uniform(-0.15, 0.15, len(ippo)), 100 * ippo.success_rate, s=22,
               color=method_colour(b), label=f"{method_label(b)}: its {len(ippo)} seeds")
    for i, k in enumerate(replicates, start=1):
        g = magail[magail.expert == k]
        ax.scatter(i + rng.uniform(-0.12, 0.12, len(g)), 100 * g.success_rate, s=22,
                   color=method_colour(a), label=f"{method_label(a)}: the seeds of each expert"
                   if i == 1 else None)
        ax.scatter([i + 0.3], [100 * g.expert_success.iloc[0]], marker="*", s=130,
                   color="w", edgecolor="k", linewidth=0.8,
                   label="the expert replicate itself" if i == 1 else None)
    for key, colour in (("MAGAIL", method_colour(a)), ("IPPO", method_colour(b))):
        v = 100 * PAPER_TABLE3[(TASK, key)]
        ax.axhline(v, color=colour, ls=":", lw=1.2)
        ax.text(len(replicates) + 0.45, v, f"paper {key} {v:.0f} %", color=colour, fontsize=8,
                ha="right", va="top" if key == "MAGAIL" else "bottom")  # right, under the stars
    ax.set_xticks(range(len(replicates) + 1),
                  [method_label(b)] + [f"e{k}" for k in replicates])
    ax.set_xlabel(f"{method_label(b)}, then {method_label(a)} by the expert replicate it imitates")
    ax.set_xlim(-0.5, len(replicates) + 0.5)
    ax.set_ylim(-2, 102)
    ax.set_ylabel("dense-closure success per seed (%)")
    ax.set_title("Hypothesis 1: the spread of seeds a paper-sized study draws from", loc="left")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    save_figure(fig, path)
