"""Generated layouts (SPEC §12, docs/robustness.md; config ``layouts``): obstacle fields never
used in training or tuning, in families with one difficulty parameter each.

- ``forest``: cylinders at uniform random places in the route region, radii drawn in
  ``radius``; the parameter is the density, cylinders per 1000 m^2 of the route region
  (``region_x`` x ``2 corridor``).
- ``slalom``: ``walls`` walls of cylinders across the task area at about equal spacing along
  ``region_x``, each from one edge of the area to ``value`` m past the route (sides alternating,
  the first drawn): the parameter is that lateral offset, how far the vehicles must weave.
- ``wall``: one wall across the area with one gap, its centre drawn within +-``shift`` of the
  route: the parameter is the gap's width between cylinder surfaces.
- ``dense_closure``: the ring of the task ``task`` (its slots and cylinder radius) with
  ``open_per_side`` slots open where the route enters and leaves it, its centre drawn within
  +-``shift`` of the task's: the parameter is the ring's radius (smaller: narrower openings). At
  the task's radius with three open slots and no shift it is the task itself.

A layout is a pure function of (``layouts.seed``, family, level, index): its generator is seeded
from those four. A draw that is not passable is replaced by the next draw of the same
generator, so the redraw is reproducible too. Passable: every vehicle's start has
``start_clearance`` m of free space, and a channel ``vehicle.length + margin`` wide beyond the
failure distance ``termination.obstacle_min`` joins every start to ``world.x_goal`` inside the
route region |y| <= ``corridor`` (a flood fill on a ``GRID_M`` grid of the channel's centre
line). Obstacles are the (K, 3) [x, y, radius] array of ``auvpaper.sim.scenarios``.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np
import scipy.ndimage

from auvpaper.config import Config, ConfigError, LayoutFamily, Ring
from auvpaper.config_checks import channel_width, opening_width, template_ring  # noqa: F401

FAMILIES = ("forest", "slalom", "wall", "dense_closure")
PARAMETERS = {"forest": "density (cylinders per 1000 m²)",
              "slalom": "lateral offset past the route (m)",
              "wall": "gap width (m)",
              "dense_closure": "ring radius (m)"}
HARDER = {"forest": 1, "slalom": 1, "wall": -1, "dense_closure": -1}  # sign: larger is harder
GRID_M = 0.25  # m, cell of the channel check's grid


@dataclass(frozen=True)
class Layout:
    """One generated layout: its family, level (``value``) and index in the level."""

    family: str
    value: float
    index: int
    obstacles: np.ndarray  # (K, 3) [x, y, radius], m
    draws: int  # draws until one was passable (1: the first)
    seed: int  # the rollout seed of its episodes (currents), from the same four numbers
    # a ring family's ring as placed (centre as drawn, the level's radius, its open slots), whose
    # routes through or around it are classified (auvpaper.eval.routes); None for the others
    ring: Ring | None = None
    rotation: float = 0.0  # rad, of the ring's slot 0 from +x (half a slot for an even number open)


Drawn = tuple[np.ndarray, Ring | None, float]  # a draw's obstacles (K, 3), its ring and rotation


def _entropy(seed: int, family: str, value: float, index: int) -> list[int]:
    """The four numbers a layout is a function of; the level by its value (to 1 mm), so that
    adding a level leaves the others' layouts as they were."""
    return [int(seed), zlib.crc32(family.encode()), int(round(value * 1000)) % 2**32, int(index)]


def layout_rng(seed: int, family: str, value: float, index: int) -> np.random.Generator:
    """The generator of one layout's draws."""
    return np.random.default_rng(np.random.SeedSequence(_entropy(seed, family, value, index)))


def rollout_seed(seed: int, family: str, value: float, index: int) -> int:
    """The rollout seed of a layout's episodes: a 31-bit number from the same four numbers
    (spawned apart from the layout's draws)."""
    sequence = np.random.SeedSequence(_entropy(seed, family, value, index))
    return int(sequence.spawn(1)[0].generate_state(1)[0] >> 1)


# ------------------------------------------------------------------ geometry of the families


def _column(x: float, y_from: float, y_to: float, spacing: float, radius: float) -> list:
    """Cylinders centred at x from y_from towards y_to (inclusive of a last one past it)."""
    n = int(math.ceil(abs(y_to - y_from) / spacing)) + 1
    step = math.copysign(spacing, y_to - y_from)
    return [[x, y_from + k * step, radius] for k in range(n)]


def _edges(config: Config) -> tuple[float, float]:
    """y of the task area's edges, a cylinder beyond them so a wall leaves no edge gap."""
    lo, hi = config.world.area.y
    return lo - config.layouts.cylinder_radius, hi + config.layouts.cylinder_radius


def _forest(config: Config, family: LayoutFamily, value: float, rng) -> Drawn:
    lay = config.layouts
    (x0, x1), c = lay.region_x, lay.corridor
    count = int(round(value * (x1 - x0) * 2 * c / 1000.0))
    return np.column_stack([rng.uniform(x0, x1, count), rng.uniform(-c, c, count),
                            rng.uniform(*family.radius, count)]), None, 0.0


def _slalom(config: Config, family: LayoutFamily, value: float, rng) -> Drawn:
    lay = config.layouts
    (x0, x1), r, n = lay.region_x, lay.cylinder_radius, family.walls
    part = (x1 - x0) / n
    side = rng.choice([-1.0, 1.0])
    lo, hi = _edges(config)
    rows = []
    for k in range(n):
        x = x0 + part * (k + rng.uniform(0.25, 0.75))  # within the middle half of its part
        end = side * (value - r)  # the end cylinder's surface value m past the route
        rows += _column(x, end, lo if side > 0 else hi, lay.wall_spacing, r)
        side = -side
    return np.asarray(rows, dtype=float), None, 0.0


def _wall(config: Config, family: LayoutFamily, value: float, rng) -> Drawn:
    lay = config.layouts
    (x0, x1), r = lay.region_x, lay.cylinder_radius
    x, centre = rng.uniform(x0, x1), rng.uniform(-family.shift, family.shift)
    lo, hi = _edges(config)
    half = value / 2 + r  # from the gap's centre to the first cylinder centre on each side
    rows = (_column(x, centre + half, hi, lay.wall_spacing, r)
            + _column(x, centre - half, lo, lay.wall_spacing, r))
    return np.asarray(rows, dtype=float), None, 0.0


def ring_slots(slots: int, open_per_side: int) -> tuple[float, list[int]]:
    """The rotation (rad) of slot 0 from +x and the open slots: ``open_per_side`` centred on
    the angles 0 and pi (a half-slot rotation centres an even number)."""
    rotation = math.pi / slots if open_per_side % 2 == 0 else 0.0
    first = -(open_per_side // 2)
    around_0 = [(first + j) % slots for j in range(open_per_side)]
    return rotation, sorted({*around_0, *((k + slots // 2) % slots for k in around_0)})


def _dense_closure(config: Config, family: LayoutFamily, value: float, rng) -> Drawn:
    ring = template_ring(config, family)
    rotation, open_slots = ring_slots(ring.slots, family.open_per_side)
    cx, cy = np.asarray(ring.centre, float) + rng.uniform(-family.shift, family.shift, 2)
    angles = rotation + 2 * np.pi * np.array([k for k in range(ring.slots)
                                              if k not in open_slots]) / ring.slots
    placed = Ring(centre=(float(cx), float(cy)), radius=float(value), slots=ring.slots,
                  cylinder_radius=ring.cylinder_radius, open_slots=tuple(open_slots))
    return np.column_stack([cx + value * np.cos(angles), cy + value * np.sin(angles),
                            np.full(angles.size, ring.cylinder_radius)]), placed, rotation


DRAW = {"forest": _forest, "slalom": _slalom, "wall": _wall, "dense_closure": _dense_closure}



# ------------------------------------------------------------------ passability


def start_clear(obstacles: np.ndarray, starts: np.ndarray, clearance: float) -> bool:
    """No obstacle surface closer than ``clearance`` to any start (A, 2)."""
    if not len(obstacles):
        return True
    d = np.hypot(starts[:, None, 0] - obstacles[None, :, 0],
                 starts[:, None, 1] - obstacles[None, :, 1]) - obstacles[None, :, 2]
    return bool(d.min() >= clearance)


def free_grid(config: Config, obstacles: np.ndarray, x_from: float
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid points (x, y) of the route region from ``x_from`` to the goal, and whether the
    channel's centre line may pass each (half the channel plus the failure distance free)."""
    lay = config.layouts
    xs = np.arange(x_from, config.world.x_goal + GRID_M, GRID_M)
    ys = np.arange(-lay.corridor, lay.corridor + GRID_M / 2, GRID_M)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    need = config.termination.obstacle_min + channel_width(config) / 2
    free = np.ones(gx.shape, dtype=bool)
    for x, y, r in obstacles:
        free &= np.hypot(gx - x, gy - y) - r > need
    return xs, ys, free


def has_channel(config: Config, obstacles: np.ndarray, starts: np.ndarray) -> bool:
    """A channel ``channel_width`` wide joins every start (A, 2) to x_goal in the route
    region (4-connected cells of ``free_grid``)."""
    xs, ys, free = free_grid(config, obstacles, float(starts[:, 0].min()))
    labels, _ = scipy.ndimage.label(free)
    at_goal = set(np.unique(labels[-1])) - {0}
    for x, y in starts:
        i, j = int(round((x - xs[0]) / GRID_M)), int(round((y - ys[0]) / GRID_M))
        if not (0 <= j < len(ys)) or labels[i, j] not in at_goal:
            return False
    return True


def passable(config: Config, obstacles: np.ndarray, starts: np.ndarray) -> bool:
    """Every start clear and a channel from them to the goal (the module docstring)."""
    return (start_clear(obstacles, starts, config.layouts.start_clearance)
            and has_channel(config, obstacles, starts))


# ------------------------------------------------------------------ generation


def _family(config: Config, family: str) -> LayoutFamily:
    if family not in config.layouts.families:
        raise ValueError(f"unknown layout family {family!r} (config key layouts.families; "
                         f"configured: {', '.join(config.layouts.families)})")
    return config.layouts.families[family]


def generate(config: Config, family: str, value: float, index: int,
             starts: np.ndarray) -> Layout:
    """Layout ``index`` of ``family`` at level ``value``: the first passable draw of its
    generator for the formation's ``starts`` (A, 2; ``env.equations.start_positions``)."""
    fam, lay = _family(config, family), config.layouts
    rng = layout_rng(lay.seed, family, value, index)
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    for draw in range(1, lay.max_draws + 1):
        obstacles, ring, rotation = DRAW[family](config, fam, float(value), rng)
        if passable(config, obstacles, starts):
            return Layout(family, float(value), int(index), obstacles, draw,
                          rollout_seed(lay.seed, family, value, index), ring, rotation)
    raise ConfigError(f"{config.source}: config key layouts.families.{family}.values: level "
                      f"{value!r} gave no passable layout (index {index}) in "
                      f"layouts.max_draws = {lay.max_draws} draws")


def family_layouts(config: Config, family: str, starts: np.ndarray) -> list[Layout]:
    """Every layout of ``family``: ``layouts.per_level`` per level, level by level."""
    return [generate(config, family, v, k, starts)
            for v in _family(config, family).values for k in range(config.layouts.per_level)]


