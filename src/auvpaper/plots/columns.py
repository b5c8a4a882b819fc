"""Zero-shot column figures (docs/formations.md): success against column length and the
tracking error per position (from ``results/columns/table.csv``), and the trajectories of the
longest column in the continuous and dense-closure tasks (from its examples file, like Fig 12)."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from auvpaper.config import Config, with_followers
from auvpaper.eval.worlds import ALL_TASKS
from auvpaper.plots.scenarios import TASK_TITLES, draw_world
from auvpaper.plots.style import (
    LEADER_COLOUR,
    apply_style,
    method_colour,
    method_label,
    save_figure,
)


def _line_band(ax, x, y, low, high, colour, label, marker="o-") -> None:
    ax.plot(x, y, marker, color=colour, lw=1.5, ms=4, label=label)
    if np.isfinite(low).all():
        ax.fill_between(x, low, high, color=colour, alpha=0.18, lw=0)


def plot_columns(table: pd.DataFrame, path: str | os.PathLike) -> None:
    """(a) the formation's success rate against the column length, (b) the tracking error per
    position in the longest column, (c) the distance kept per position in it: all tasks, the
    mean over seeds with its 95 % CI band, per method."""
    apply_style()
    t = table[table.task == ALL_TASKS]
    longest = int(t.followers.max())
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    first = t[t.position == 1].sort_values("followers")  # formation-level numbers
    last = t[t.followers == longest].sort_values("position")
    for method, g in first.groupby("method", sort=False):
        c = method_colour(method)
        _line_band(axes[0], g.followers, g.success_rate, g.success_rate_low,
                   g.success_rate_high, c, method_label(method))
        h = last[last.method == method]
        _line_band(axes[1], h.position, h.mean_tracking_error, h.mean_tracking_error_low,
                   h.mean_tracking_error_high, c, method_label(method))
        _line_band(axes[2], h.position, h.mean_distance_error, h.mean_distance_error_low,
                   h.mean_distance_error_high, c, method_label(method))
    axes[0].set(xlabel="followers in the column", ylabel="success rate of the formation",
                title="(a) success against column length", ylim=(-0.03, 1.03),
                xticks=sorted(first.followers.unique()))
    axes[1].set(xlabel="position in the column (1 = behind the leader)",
                ylabel="mean tracking error e_t (Eq. 22)",
                title=f"(b) tracking error per position, {longest} followers",
                xticks=range(1, longest + 1))
    axes[2].set(xlabel="position in the column (1 = behind the leader)",
                ylabel="mean |g_F - 15| to the predecessor (m)",
                title=f"(c) distance kept per position, {longest} followers",
                xticks=range(1, longest + 1))
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(6, len(labels)), frameon=False,
               bbox_to_anchor=(0.5, -0.08))
    fig.suptitle("Zero-shot columns: the one-follower policies, the follower network copied to "
                 "every position (all tasks; mean over seeds, 95 % CI)", y=1.02)
    fig.tight_layout()
    save_figure(fig, path)


def follower_colours(n: int) -> list:
    """A shade per follower, dark (behind the leader) to light (the column's end)."""
    return [plt.cm.Reds(v) for v in np.linspace(0.85, 0.4, n)]


def plot_column_trajectories(config: Config, examples: list, methods: list[str],
                             path: str | os.PathLike) -> None:
    """A panel per task (rows) and method (columns): the x-y paths of the leader and of every
    follower of the longest column in one episode (episode 0 of the method's first seed)."""
    apply_style()
    followers = max(len(positions) for _, positions, _ in examples) - 1
    config = with_followers(config, followers, "the examples file's agents")
    tasks = list(dict.fromkeys(label["task"] for label, _, _ in examples))
    shown = [m for m in methods if any(label["method"] == m for label, _, _ in examples)]
    fig, axes = plt.subplots(len(tasks), len(shown), figsize=(6.2 * len(shown), 3.3 * len(tasks)),
                             squeeze=False)
    for label, positions, success in examples:
        if label["method"] not in shown:
            continue
        ax = axes[tasks.index(label["task"]), shown.index(label["method"])]
        draw_world(ax, config, label["task"], legend=False)
        agents = list(positions)
        colours = [LEADER_COLOUR, *follower_colours(len(agents) - 1)]
        for agent, colour in zip(agents, colours, strict=True):
            xy = positions[agent]
            ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.3,
                    ls="-" if agent == "leader" else "--", label=agent.replace("_", " "))
            ax.plot(*xy[-1], "o", color=colour, ms=3)
        outcome = "success" if success else "failed"
        ax.set_title(f"{method_label(label['method'])}, seed {label['seed']}: "
                     f"{TASK_TITLES.get(label['task'], label['task'])} ({outcome})", fontsize=9)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), frameon=False,
               bbox_to_anchor=(0.5, -0.04))
    fig.suptitle("A column of followers with the copied one-follower policy (evaluation "
                 "episode 0)", y=1.01)
    fig.tight_layout()
    save_figure(fig, path)
