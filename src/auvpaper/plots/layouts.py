"""Unseen-layout figures (``auvpaper.eval.layouts``): success against difficulty, a panel per
family; and a few example layouts with the trajectories of the compared methods."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.eval.layouts import PAPER_IPPO_DENSE_CLOSURE
from auvpaper.plots.scenarios import draw_world
from auvpaper.plots.style import apply_style, method_colour, method_label, save_figure
from auvpaper.sim.layouts import HARDER, PARAMETERS


def _ticks(t: pd.DataFrame) -> list[str]:
    """Values, with the opening width (in brackets) under each when the family has one."""
    t = t.drop_duplicates("value").sort_values("value")
    if t.opening_width_m.notna().all():
        return [f"{v:g}\n({w:.1f})" for v, w in zip(t.value, t.opening_width_m, strict=True)]
    return [f"{v:g}" for v in t.value]


def plot_layouts(tables: Mapping[str, pd.DataFrame], path: str | os.PathLike) -> None:
    """One panel per family (``tables[family]``, an ``eval.layouts.family_table`` slice):
    success rate against the difficulty parameter (harder to the right), a line and CI band
    per method."""
    apply_style()
    names = list(tables)
    cols = min(2, len(names))
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 4.0 * rows), sharey=True,
                             squeeze=False)
    for ax, family in zip(axes.flat, names, strict=False):
        t = tables[family].sort_values("value")
        for method, g in t.groupby("method", sort=False):
            c = method_colour(method)
            ax.plot(g.value, g.success_rate, "o-", color=c, lw=1.5, ms=4,
                    label=method_label(method))
            if g.success_rate_low.notna().all():
                ax.fill_between(g.value, g.success_rate_low, g.success_rate_high, color=c,
                                alpha=0.15, lw=0)
        if family == "dense_closure":
            ax.axhline(PAPER_IPPO_DENSE_CLOSURE, color="k", ls=":", lw=1.2)
            ax.text(0.02, PAPER_IPPO_DENSE_CLOSURE + 0.015, "paper's IPPO, dense closure "
                    f"({100 * PAPER_IPPO_DENSE_CLOSURE:.0f} %)",
                    transform=ax.get_yaxis_transform(), fontsize=8)
        ax.set_xticks(sorted(t.value.unique()), _ticks(t))
        if HARDER[family] < 0:
            ax.invert_xaxis()  # harder to the right in every panel
        opening = ("\n(free opening beyond the failure distance, m)"
                   if t.opening_width_m.notna().all() else "")
        ax.set_xlabel(f"{PARAMETERS[family]}  (→ harder){opening}")
        n = int(t.layouts.iloc[0])
        ax.set_title(f"{family.replace('_', ' ')} ({n} layouts per level)")
        ax.set_ylim(-0.03, 1.03)
    for ax in axes[:, 0]:
        ax.set_ylabel("success rate")
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, frameon=False,
               bbox_to_anchor=(0.5, -0.06 - 0.02 * (rows > 1)))
    fig.suptitle("Final policies on generated layouts never seen in training: mean over seeds, "
                 "95 % CI band", y=1.01)
    fig.tight_layout()
    save_figure(fig, path)


def plot_layout_examples(config: Config, examples: list, methods: list[str],
                         path: str | os.PathLike) -> None:
    """A panel per example layout (rows: families, columns: their example levels): the layout
    and the leader's (solid) and follower's (dashed) paths of each of ``methods`` in one
    episode; a cross marks where a failed episode ended."""
    apply_style()
    families = list(dict.fromkeys(lb["family"] for lb, _, _ in examples))
    panels = sorted(dict.fromkeys((lb["family"], lb["value"]) for lb, _, _ in examples),
                    key=lambda p: (families.index(p[0]), HARDER[p[0]] * p[1]))  # easier first
    cols = max(sum(f == fam for f, _ in panels) for fam in families)
    fig, axes = plt.subplots(len(families), cols, figsize=(6.4 * cols, 3.3 * len(families)),
                             squeeze=False)
    drawn = set()
    outcomes: dict[tuple, list[str]] = {}
    for label, positions, success in examples:
        if label["method"] not in methods:
            continue
        key = (label["family"], label["value"])
        row = families.index(label["family"])
        col = [p for p in panels if p[0] == label["family"]].index(key)
        ax = axes[row, col]
        if key not in drawn:
            draw_world(ax, config, "", legend=False, obstacles=np.asarray(label["obstacles"]))
            drawn.add(key)
        c = method_colour(label["method"])
        for agent, ls in (("leader", "-"), ("follower", "--")):
            xy = positions[agent]
            ax.plot(xy[:, 0], xy[:, 1], color=c, ls=ls, lw=1.3,
                    label=f"{method_label(label['method'])} {agent}")
            if not success:
                ax.plot(*xy[-1], "x", color=c, ms=7, mew=2)
        outcomes.setdefault(key, []).append(
            f"{method_label(label['method'])}: {'success' if success else 'failed'}")
        ax.set_title(f"{label['family'].replace('_', ' ')}, "
                     f"{PARAMETERS[label['family']].split(' (')[0]} {label['value']:g} — "
                     f"{'; '.join(outcomes[key])}", fontsize=9)
    for ax in axes.flat:
        if not ax.has_data():
            ax.set_visible(False)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    handles.append(plt.Line2D([], [], color="k", marker="x", ls="none", mew=2))
    labels.append("where a failed episode ended")
    fig.legend(handles, labels, loc="lower center", ncol=5, frameon=False,
               bbox_to_anchor=(0.5, -0.04))
    fig.suptitle("Example generated layouts (layout 0 of a middle and the hardest level) and one "
                 "episode of each method's first seed", y=1.01)
    fig.tight_layout()
    save_figure(fig, path)
