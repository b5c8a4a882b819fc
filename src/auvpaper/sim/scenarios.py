"""Obstacle layouts of the tasks (SPEC §2), built from the config's data."""

from __future__ import annotations

from typing import Any

import numpy as np

from auvpaper.config import Config


def layout_obstacles(task: dict[str, Any]) -> np.ndarray:
    """(K, 3) array of [x, y, radius]: the listed cylinders, then each ring's occupied slots.

    Ring slot k sits at angle 2 pi k / slots from +x around the ring's centre.
    """
    rows = [list(map(float, o)) for o in task.get("obstacles", [])]
    for ring in task.get("rings", []):
        cx, cy = ring["centre"]
        open_slots = set(ring["open_slots"])
        for k in range(ring["slots"]):
            if k in open_slots:
                continue
            angle = 2.0 * np.pi * k / ring["slots"]
            rows.append(
                [
                    cx + ring["radius"] * np.cos(angle),
                    cy + ring["radius"] * np.sin(angle),
                    float(ring["cylinder_radius"]),
                ]
            )
    return np.asarray(rows, dtype=float).reshape(-1, 3)


def task_obstacles(config: Config, task: str) -> np.ndarray:
    """Obstacles of a named task; an unknown name is an error listing the known ones."""
    return layout_obstacles(config.task(task))
