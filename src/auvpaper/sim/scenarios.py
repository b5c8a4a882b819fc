"""Obstacle layouts of the tasks (SPEC §2), built from the config's data."""

from __future__ import annotations

import numpy as np

from auvpaper.config import Config, TaskConfig


def layout_obstacles(task: TaskConfig) -> np.ndarray:
    """(K, 3) array of [x, y, radius]: the listed cylinders, then each ring's occupied slots.

    Ring slot k sits at angle 2 pi k / slots from +x around the ring's centre.
    """
    rows = [list(o) for o in task.obstacles]
    for ring in task.rings:
        cx, cy = ring.centre
        for k in range(ring.slots):
            if k in ring.open_slots:
                continue
            angle = 2.0 * np.pi * k / ring.slots
            rows.append([cx + ring.radius * np.cos(angle), cy + ring.radius * np.sin(angle),
                         ring.cylinder_radius])
    return np.asarray(rows, dtype=float).reshape(-1, 3)


def task_obstacles(config: Config, task: str) -> np.ndarray:
    """Obstacles of a named task; an unknown name is an error listing the known ones."""
    return layout_obstacles(config.tasks[task])
