"""The three task layouts to scale: task area, route, starts, goal and obstacles."""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Rectangle

from auvpaper.config import Config
from auvpaper.env.equations import area_x_min, start_positions
from auvpaper.plots.style import (
    FOLLOWER_COLOUR,
    LEADER_COLOUR,
    OBSTACLE_COLOUR,
    apply_style,
    save_figure,
)
from auvpaper.sim.scenarios import task_obstacles

TASK_TITLES = {
    "original": "original task",
    "continuous": "continuous obstacles",
    "dense_closure": "dense closure obstacles",
}


def draw_world(ax: plt.Axes, config: Config, task: str, legend: bool = True,
               obstacles: np.ndarray | None = None) -> None:
    """Draw the task area, the route, the goal, the starts and the task's obstacles on ``ax``
    (a column of followers: every follower's start, the area's moved-back edge; ``obstacles``
    (K, 3), e.g. a generated layout's, instead of the task's)."""
    w = config.world
    (x0, x1), (y0, y1) = (area_x_min(config), w.area.x[1]), w.area.y
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="#e08a00", lw=1.5,
                           label="task area Ω"))
    ax.plot([x0, w.x_goal], [0, 0], color="#c0392b", lw=1.2, label="route y = 0")
    ax.axvline(w.x_goal, color="#c0392b", lw=0.8, ls="--")
    ax.annotate("goal", (w.x_goal, y1), textcoords="offset points", xytext=(-26, -14), fontsize=8)
    shown = task_obstacles(config, task) if obstacles is None else obstacles
    for k, (x, y, r) in enumerate(shown):
        ax.add_patch(Circle((x, y), r, color=OBSTACLE_COLOUR, alpha=0.85,
                            label="obstacle (to scale)" if k == 0 else None))
    starts = start_positions(config)
    ax.plot(*starts[0], marker=">", color=LEADER_COLOUR, ms=8, ls="none", label="leader start")
    ax.plot(*starts[1:].T, marker=">", color=FOLLOWER_COLOUR, ms=8, ls="none",
            label="follower start" + "s" * (len(starts) > 2))
    ax.set_xlim(x0 - 5, x1 + 5)
    ax.set_ylim(y0 - 5, y1 + 5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if legend:
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)


def plot_scenarios(config: Config, tasks: list[str], path: str | os.PathLike) -> None:
    apply_style()
    fig, axes = plt.subplots(len(tasks), 1, figsize=(10, 3.3 * len(tasks)), squeeze=False)
    for k, (ax, task) in enumerate(zip(axes[:, 0], tasks, strict=True)):
        draw_world(ax, config, task, legend=k == 0)
        n = len(task_obstacles(config, task))
        ax.set_title(f"{TASK_TITLES.get(task, task)} ({n} cylinders)")
    fig.tight_layout()
    save_figure(fig, path)
