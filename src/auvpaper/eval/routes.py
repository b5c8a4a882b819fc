"""Which way a vehicle passed a ring of cylinders (SPEC §13): *through* an opening, *around* the
ring, or it *failed*.

A path goes *through* when it crosses the ring's circle, inwards and outwards, and every crossing
lies in an opening (an open slot of the ring); *around* when it never crosses the circle while
covering the ring's x-range; a failed episode is *failed* (its reason is the episode's own). A
successful path that fits neither (e.g. it crossed the circle between two closed slots) is
*other*, kept apart so that it can be seen rather than folded into a class it does not meet.
"""

from __future__ import annotations

import math

import numpy as np

from auvpaper.config import Ring

ROUTES = ("through", "around", "failed", "other")
ROUTE_COLUMNS = tuple(f"route_{r}" for r in ROUTES)  # a table's columns: each route's share


def crossings(path: np.ndarray, centre, radius: float) -> list[tuple[int, float]]:
    """Where the path (T, 2) crosses the circle: (+1 inwards or -1 outwards, angle in rad from
    +x), the crossing point interpolated linearly within its segment."""
    rel = np.asarray(path, float) - np.asarray(centre, float)
    outside = np.hypot(rel[:, 0], rel[:, 1]) - radius
    out = []
    for t in np.flatnonzero(np.sign(outside[:-1]) * np.sign(outside[1:]) < 0):
        f = outside[t] / (outside[t] - outside[t + 1])
        x, y = rel[t] + f * (rel[t + 1] - rel[t])
        out.append((1 if outside[t] > 0 else -1, math.atan2(y, x)))
    return out


def in_opening(angle: float, ring: Ring, rotation: float = 0.0) -> bool:
    """The slot nearest ``angle`` is open (slot k sits at angle rotation + 2 pi k / slots from
    +x; a task's ring has no rotation, a generated one may: ``sim.layouts.Layout``)."""
    k = round((angle - rotation) / (2 * math.pi / ring.slots)) % ring.slots
    return k in ring.open_slots


def classify_route(path: np.ndarray, ring: Ring, success: bool, rotation: float = 0.0) -> str:
    """One of ``ROUTES`` for a vehicle's path (T, 2) past ``ring`` (its slot 0 at ``rotation``
    from +x) in an episode that ended in ``success`` or not."""
    if not success:
        return "failed"
    cross = crossings(path, ring.centre, ring.radius)
    if not cross:
        x0, x1 = ring.centre[0] - ring.radius, ring.centre[0] + ring.radius
        covers = path[:, 0].min() <= x0 and path[:, 0].max() >= x1
        return "around" if covers else "other"
    directions = {d for d, _ in cross}
    if directions == {1, -1} and all(in_opening(a, ring, rotation) for _, a in cross):
        return "through"
    return "other"


def leader_route(path: np.ndarray, ring: Ring, success: bool, rotation: float = 0.0
                 ) -> dict[str, float]:
    """The leader's route (``classify_route``) as one 0/1 value per ``ROUTE_COLUMNS``: their
    means over episodes are the routes' shares."""
    route = classify_route(path, ring, success, rotation)
    return {f"route_{r}": float(route == r) for r in ROUTES}
