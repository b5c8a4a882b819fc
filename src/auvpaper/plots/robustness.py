"""Robustness figure: a panel per sweep, success rate against the swept value per method.

From the sweep tables only (``auvpaper.eval.robustness``): the mean over seeds of the success
rate on all evaluation tasks, a line and a CI band per method, the nominal value as a
dotted line and the values beyond what training saw shaded as extrapolation.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from auvpaper.eval.worlds import ALL_TASKS
from auvpaper.plots.style import apply_style, method_colour, method_label, save_figure

EXTRAPOLATION_COLOUR = "#d9d9d9"


def _shade_extrapolation(ax, table: pd.DataFrame) -> None:
    """Shade each extrapolated value's span, half-way to its neighbours (to the edges)."""
    values = np.sort(table.value.unique())
    flagged = set(table.loc[table.extrapolation, "value"])
    step = np.diff(values).min() if len(values) > 1 else 1.0
    edges = np.concatenate([[values[0] - step / 2], (values[1:] + values[:-1]) / 2,
                            [values[-1] + step / 2]])
    for k, v in enumerate(values):
        if v in flagged:
            ax.axvspan(edges[k], edges[k + 1], color=EXTRAPOLATION_COLOUR, alpha=0.45, lw=0,
                       zorder=0)
    ax.set_xlim(edges[0], edges[-1])


def _tick_labels(table: pd.DataFrame) -> list[str]:
    """Values, with the turning radius under each when the sweep changes the vehicle."""
    t = table.drop_duplicates("value").sort_values("value")
    if "turning_radius_m" in t and t.turning_radius_m.notna().all():
        return [f"{v:g}\nR {r:.1f} m" for v, r in zip(t.value, t.turning_radius_m, strict=True)]
    return [f"{v:g}" for v in t.value]


def plot_robustness(tables: Mapping[str, pd.DataFrame], labels: Mapping[str, str],
                    path: str | os.PathLike) -> None:
    """One panel per sweep (``tables[name]``, x label ``labels[name]``); success rate over the
    evaluation tasks against the value, per method."""
    apply_style()
    names = list(tables)
    cols = min(3, len(names))
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.9 * rows), sharey=True,
                             squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        table = tables[name]
        t = table[table.task == ALL_TASKS].sort_values("value")
        _shade_extrapolation(ax, t)
        for method, g in t.groupby("method", sort=False):
            c = method_colour(method)
            ax.plot(g.value, g.success_rate, "o-", color=c, lw=1.5, ms=4,
                    label=method_label(method))
            if g.success_rate_low.notna().all():
                ax.fill_between(g.value, g.success_rate_low, g.success_rate_high, color=c,
                                alpha=0.2, lw=0)
        nominal = t.loc[t.nominal, "value"].iloc[0]
        ax.axvline(nominal, color="k", ls=":", lw=1.2)
        ax.set_xticks(sorted(t.value.unique()), _tick_labels(t))
        ax.set_title(name.replace("_", " "))
        ax.set_xlabel(labels[name])
        ax.set_ylim(-0.03, 1.03)
    for ax in axes[:, 0]:
        ax.set_ylabel("success rate (all tasks)")
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    handles, names_ = axes.flat[0].get_legend_handles_labels()
    handles += [plt.Line2D([], [], color="k", ls=":"),
                plt.Rectangle((0, 0), 1, 1, color=EXTRAPOLATION_COLOUR, alpha=0.45)]
    names_ += ["nominal world", "extrapolation (beyond what training saw)"]
    fig.legend(handles, names_, loc="lower center", ncol=4, frameon=False,
               bbox_to_anchor=(0.5, -0.04 - 0.02 * (rows > 1)))
    fig.suptitle("Final policies in perturbed worlds: mean over seeds, 95 % CI band",
                 y=1.01)
    fig.tight_layout()
    save_figure(fig, path)
