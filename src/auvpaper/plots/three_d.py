"""The 3-D study's trajectories (SPEC §14): per task a top view (x, y) and a side view
(x, depth) of one evaluation episode per method, the obstacles with their vertical extent.

The episode is the one Fig 9-13 show (``plots.episodes``: episode 0 of the first seed). In
the side view a prism is drawn solid where its footprint crosses the route's vertical plane
(y = 0) and faint elsewhere, so that a ring's far cylinders do not hide the opening's depths.
"""

from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Rectangle

from auvpaper.config import Config
from auvpaper.env.equations import area_x_min
from auvpaper.plots.style import (
    OBSTACLE_COLOUR,
    apply_style,
    method_colour,
    method_label,
    save_figure,
)
from auvpaper.sim.prisms import BOX, route_depth, task_prisms

AGENT_STYLES = (("leader", "-"), ("follower", "--"))
ROUTE_STYLE = {"color": "#555555", "lw": 1.0, "ls": ":"}  # not a method's colour


def _footprint(row: np.ndarray) -> tuple[float, float, float, float]:
    """A prism's x and y extent: (x0, x1, y0, y1)."""
    shape, x, y, a, b = row[:5]
    half_y = b if shape == BOX else a
    return x - a, x + a, y - half_y, y + half_y


def _top_view(ax: plt.Axes, config: Config, prisms: np.ndarray) -> None:
    w = config.world
    x0, x1 = area_x_min(config), w.area.x[1]
    (y0, y1) = w.area.y
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="#e08a00", lw=1.2))
    ax.plot([x0, w.x_goal], [0, 0], **ROUTE_STYLE)
    for row in prisms:
        if row[0] == BOX:
            a, b, c, d = _footprint(row)
            ax.add_patch(Rectangle((a, c), b - a, d - c, color=OBSTACLE_COLOUR, alpha=0.6))
        else:
            ax.add_patch(Circle((row[1], row[2]), row[3], color=OBSTACLE_COLOUR, alpha=0.6))
    ax.set_xlim(x0 - 5, x1 + 5)
    ax.set_ylim(y0 - 5, y1 + 5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _side_view(ax: plt.Axes, config: Config, task: str, prisms: np.ndarray) -> None:
    w, bottom = config.world, config.three_d.bottom
    x0, x1 = area_x_min(config), w.area.x[1]
    ax.axhspan(bottom, bottom + 2.0, color="#8d6e63", alpha=0.5)  # the seabed
    ax.axhline(0.0, color="#1f77b4", lw=1.0)  # the surface
    ax.plot([x0, w.x_goal], [route_depth(config, task)] * 2, label="route depth", **ROUTE_STYLE)
    for row in prisms:
        a, b, c, d = _footprint(row)
        on_route = c <= 0.0 <= d
        ax.add_patch(Rectangle((a, row[5]), b - a, row[6] - row[5], color=OBSTACLE_COLOUR,
                               alpha=0.75 if on_route else 0.12, lw=0))
    ax.set_xlim(x0 - 5, x1 + 5)
    ax.set_ylim(bottom + 2.0, -1.0)  # depth down
    ax.set_xlabel("x (m)")
    ax.set_ylabel("depth (m)")


def plot_three_d_trajectories(config: Config, panels: list[tuple[str, dict[str, dict]]],
                              path: str | os.PathLike) -> None:
    """One row per task: its top view and side view, leader solid and follower dashed per
    method. ``panels``: (task, method -> ``episode_trace`` with ``depth``)."""
    apply_style()
    fig, axes = plt.subplots(len(panels), 2, figsize=(14, 3.4 * len(panels)), squeeze=False,
                             gridspec_kw={"width_ratios": [1, 1.15]})
    for (top, side), (task, traces) in zip(axes, panels, strict=True):
        prisms = task_prisms(config, task)
        _top_view(top, config, prisms)
        _side_view(side, config, task, prisms)
        for method, tr in traces.items():
            ok = "" if tr["success"] else " (failed)"
            for agent, ls in AGENT_STYLES:
                xy, depth = tr[agent]["position"], tr[agent]["depth"]
                kw = {"color": method_colour(method), "ls": ls, "lw": 1.3}
                top.plot(xy[:, 0], xy[:, 1], **kw)
                side.plot(xy[:, 0], depth, label=f"{method_label(method)} {agent}{ok}", **kw)
        top.set_title(f"{task}: top view")
        side.set_title(f"{task}: side view (obstacles on y = 0 solid)")
        side.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.suptitle("3-D tasks: one test episode per method (evaluation episode 0, first seed)",
                 y=1.0)
    fig.tight_layout()
    save_figure(fig, path)
