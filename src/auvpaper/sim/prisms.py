"""Obstacles with height and the 3-D rangefinders (SPEC §14, ``three_d``).

An obstacle is a vertical prism: a cylinder or an axis-aligned box between a top and a bottom
depth, one row [shape, x, y, a, b, top, bottom] of a (P, 7) array (shape ``CYLINDER``: a is the
radius; ``BOX``: a, b are the half length along x and the half width along y). Depth is positive
down, from the surface (0) to the flat seabed (``three_d.bottom``).

Two sensors, both levelled (they ignore roll and pitch, as a gimballed or stabilised sonar):

- the paper's horizontal fan (M rays over the span S, q sectors) cast in the horizontal plane at
  the vehicle's depth, against the prisms that span that depth: ``horizontal_sectors``, exact over
  the M rays like the planar ``sector_distances`` (cylinders by the planar kernel, boxes by each
  sector's candidate rays: its end rays and the rays next to each edge's closest point);
- a vertical fan of rays at the elevations of ``three_d.elevations`` in the vertical plane of the
  heading (``vertical_fan``): each ray reads its first hit on a prism, the surface or the seabed,
  and also reports its first hit on a prism alone (what the obstacle reward judges).

``cast_bruteforce`` is the reference the tests hold both against: it marches each ray in small
steps through the solids.
"""

from __future__ import annotations

import math

import numpy as np

from auvpaper._jit import kernel
from auvpaper.config import Config
from auvpaper.sim.fastmath import atan2
from auvpaper.sim.scenarios import layout_obstacles
from auvpaper.sim.sensors import sector_distances

CYLINDER, BOX = 0, 1
SHAPES = {"cylinder": CYLINDER, "box": BOX}
TINY = 1e-12  # a direction component below it is taken as zero


def task_prisms(config: Config, task: str) -> np.ndarray:
    """(P, 7) prisms of a task in 3-D: a ``three_d.tasks`` entry (its ``like`` task's cylinders
    and its rings standing surface to seabed, the open slots closed outside ``open_depth``, then
    its prisms), or a planar task whose cylinders stand surface to seabed."""
    t = config.three_d
    bottom = t.bottom
    spec = t.tasks.get(task)
    if spec is None:
        if task not in config.tasks:
            raise KeyError(f"unknown task {task!r}: tasks {sorted(config.tasks)}, three_d.tasks "
                           f"{sorted(t.tasks)}")
        return full_height(layout_obstacles(config.tasks[task]), bottom)
    rows = [full_height(layout_obstacles(config.tasks[spec.like]), bottom)] if spec.like else []
    for ring in spec.rings:
        top, low = ring.open_depth
        cx, cy = ring.centre
        for k in range(ring.slots):
            angle = 2.0 * np.pi * k / ring.slots
            x, y = cx + ring.radius * np.cos(angle), cy + ring.radius * np.sin(angle)
            spans = [(0.0, bottom)] if k not in ring.open_slots else [(0.0, top), (low, bottom)]
            rows += [np.array([[CYLINDER, x, y, ring.cylinder_radius, 0.0, a, b]])
                     for a, b in spans if b > a]
    for p in spec.prisms:
        top, low = p.depth if p.depth is not None else (0.0, bottom)
        half = (*p.size, 0.0)[:2]
        rows.append(np.array([[SHAPES[p.shape], *p.centre, *half, top, low]]))
    return np.ascontiguousarray(np.concatenate(rows) if rows else np.zeros((0, 7)), dtype=float)


def route_depth(config: Config, task: str) -> float:
    """The depth of a task's route (the leader's target, m): a ``three_d.tasks`` entry's
    ``route_depth``, or the depth the 6-DOF model holds for a planar task."""
    spec = config.three_d.tasks.get(task)
    return float(spec.route_depth if spec is not None else config.vehicle.six_dof.depth)


def full_height(circles: np.ndarray, bottom: float) -> np.ndarray:
    """(K, 7) prisms of (K, 3) circles [x, y, radius]: cylinders from the surface to ``bottom``."""
    n = len(circles)
    return np.column_stack([np.full(n, CYLINDER), circles, np.zeros(n), np.zeros(n),
                            np.full(n, bottom)])


def risen(prisms: np.ndarray, height: float, bottom: float) -> np.ndarray:
    """(P, 7) ``prisms`` at ``height`` (0 flat, 1 as they stand) of their extent from their
    base: one standing on the seabed grows up from it, one hanging from the surface grows down
    from it; one standing surface to seabed (a planar obstacle) or floating between them stays
    as it is. The training curriculum of ``three_d.obstacle_rise`` (SPEC §14)."""
    out = np.array(prisms, dtype=float, copy=True)
    h = min(max(float(height), 0.0), 1.0)
    top, low = out[:, 5], out[:, 6]
    standing = (top > 0.0) & (low >= bottom)
    hanging = (top <= 0.0) & (low < bottom)
    out[standing, 5] = bottom - h * (bottom - top[standing])
    out[hanging, 6] = h * low[hanging]
    return out


@kernel
def _slab(o, d, lo, hi):
    """Entry and exit parameters of the ray o + t d through lo <= x <= hi (one axis)."""
    if abs(d) < TINY:
        if lo <= o <= hi:
            return -math.inf, math.inf
        return math.inf, -math.inf
    a = (lo - o) / d
    b = (hi - o) / d
    return min(a, b), max(a, b)


@kernel
def ray_prism(px, py, pz, dx, dy, dz, prisms, j):
    """Distance along the unit ray (dx, dy, dz) from (px, py, depth pz) to prism j's surface;
    0 from inside, inf when it misses."""
    t0, t1 = _slab(pz, dz, prisms[j, 5], prisms[j, 6])
    if prisms[j, 0] == BOX:
        a0, a1 = _slab(px, dx, prisms[j, 1] - prisms[j, 3], prisms[j, 1] + prisms[j, 3])
        b0, b1 = _slab(py, dy, prisms[j, 2] - prisms[j, 4], prisms[j, 2] + prisms[j, 4])
        t0, t1 = max(t0, a0, b0), min(t1, a1, b1)
    else:
        ox, oy = px - prisms[j, 1], py - prisms[j, 2]
        r = prisms[j, 3]
        a = dx * dx + dy * dy
        c = ox * ox + oy * oy - r * r
        if a < TINY:
            if c > 0.0:
                return math.inf
        else:
            b = ox * dx + oy * dy
            disc = b * b - a * c
            if disc < 0.0:
                return math.inf
            root = math.sqrt(disc)
            t0, t1 = max(t0, (-b - root) / a), min(t1, (-b + root) / a)
    if t0 > t1 or t1 < 0.0:
        return math.inf
    return max(t0, 0.0)


@kernel
def prism_clearance(px, py, pz, prisms):
    """The distance from (px, py, depth pz) to the nearest prism's surface (m; <= 0 inside)."""
    best = math.inf
    for j in range(prisms.shape[0]):
        ex = abs(px - prisms[j, 1]) - prisms[j, 3]
        ey = abs(py - prisms[j, 2]) - (prisms[j, 4] if prisms[j, 0] == BOX else prisms[j, 3])
        ez = max(prisms[j, 5] - pz, pz - prisms[j, 6])
        # a lower bound on the distance below (a box's exact inside): one above the nearest so
        # far, by a margin far above rounding, cannot lower it, so it is skipped
        if max(ex, ey, ez) > best + 1e-9 * (1.0 + abs(best)):
            continue
        if prisms[j, 0] == BOX:
            horizontal = math.hypot(max(ex, 0.0), max(ey, 0.0))
            inner = max(ex, ey)
        else:
            h = math.hypot(px - prisms[j, 1], py - prisms[j, 2]) - prisms[j, 3]
            horizontal = max(h, 0.0)
            inner = h
        if inner <= 0.0 and ez <= 0.0:
            best = min(best, max(inner, ez))
        else:
            best = min(best, math.hypot(horizontal, max(ez, 0.0)))
    return best


@kernel
def _box_ray_2d(px, py, theta, prisms, j):
    """The horizontal ray at angle theta against box j (which spans the ray's depth)."""
    return ray_prism(px, py, 0.5 * (prisms[j, 5] + prisms[j, 6]), math.cos(theta),
                     math.sin(theta), 0.0, prisms, j)


@kernel
def _box_sectors(px, py, psi, prisms, j, n_rays, span, n_sectors, max_range, out):
    """Lower each sector of ``out`` to box j's nearest hit over that sector's rays; True when the
    vehicle is inside the box's footprint."""
    cx, cy, hx, hy = prisms[j, 1], prisms[j, 2], prisms[j, 3], prisms[j, 4]
    if abs(px - cx) <= hx and abs(py - cy) <= hy:
        return True
    step = span / (n_rays - 1)
    first = psi - 0.5 * span
    # the corners' angles from the first ray, unwrapped around the bearing of the centre
    centre = atan2(cy - py, cx - px) - first
    centre -= 2.0 * math.pi * math.floor((centre + math.pi - 0.5 * span) / (2.0 * math.pi))
    # candidate directions (ray units from the first ray): the four corners and the feet of the
    # perpendiculars to the faces the vehicle sees; along a face the hit distance is h / cos of
    # the angle from its foot, so a sector's least hit is at an end ray or next to one of them
    marks = np.empty(8)
    lo_angle, hi_angle = math.inf, -math.inf
    m = 0
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            rel = atan2(cy + sy * hy - py, cx + sx * hx - px) - first
            rel -= 2.0 * math.pi * math.floor((rel - centre + math.pi) / (2.0 * math.pi))
            lo_angle, hi_angle = min(lo_angle, rel), max(hi_angle, rel)
            marks[m] = rel / step
            m += 1
    for seen, direction in ((px < cx - hx, 0.0), (px > cx + hx, math.pi),
                            (py < cy - hy, 0.5 * math.pi), (py > cy + hy, -0.5 * math.pi)):
        if seen:
            rel = direction - first
            rel -= 2.0 * math.pi * math.floor((rel - centre + math.pi) / (2.0 * math.pi))
            marks[m] = rel / step
            m += 1
    lo = max(int(math.ceil(lo_angle / step - 1e-9)), 0)
    hi = min(int(math.floor(hi_angle / step + 1e-9)), n_rays - 1)
    if lo > hi:
        return False
    per_sector = n_rays // n_sectors
    for k in range(lo // per_sector, hi // per_sector + 1):
        a = max(k * per_sector, lo)
        b = min(k * per_sector + per_sector - 1, hi)
        best = min(_box_ray_2d(px, py, first + a * step, prisms, j),
                   _box_ray_2d(px, py, first + b * step, prisms, j))
        for c in range(m):
            for ray in (int(math.floor(marks[c])), int(math.floor(marks[c])) + 1):
                if a <= ray <= b:
                    best = min(best, _box_ray_2d(px, py, first + ray * step, prisms, j))
        if best <= max_range and best < out[k]:
            out[k] = best
    return False


@kernel
def horizontal_sectors(px, py, pz, psi, prisms, scratch, n_rays, span, n_sectors, max_range,
                       out):
    """The paper's q sector distances in the horizontal plane at depth pz (written into ``out``),
    against the prisms that span that depth; ``scratch`` (P, 3) holds their circles."""
    count = 0
    for j in range(prisms.shape[0]):
        if prisms[j, 0] == CYLINDER and prisms[j, 5] <= pz <= prisms[j, 6]:
            scratch[count, 0] = prisms[j, 1]
            scratch[count, 1] = prisms[j, 2]
            scratch[count, 2] = prisms[j, 3]
            count += 1
    sector_distances(px, py, psi, scratch[:count], n_rays, span, n_sectors, max_range, out)
    inside = False
    for k in range(n_sectors):
        inside = inside or out[k] == 0.0
    for j in range(prisms.shape[0]):
        if prisms[j, 0] == BOX and prisms[j, 5] <= pz <= prisms[j, 6]:
            inside = _box_sectors(px, py, psi, prisms, j, n_rays, span, n_sectors, max_range,
                                  out) or inside
    if inside:
        for k in range(n_sectors):
            out[k] = 0.0


@kernel
def _off_plane(ox, oy, cp, sp, prisms, j):
    """Whether prism j (its centre at (ox, oy) from the vehicle) lies clear of the heading's
    vertical plane by a margin far above rounding, so that every ray of the vertical fan misses
    it as ``ray_prism`` computes it: its footprint's half extent across the plane is below the
    centre's distance from it (the same ``min`` as casting them, far fewer operations)."""
    across = abs(oy * cp - ox * sp)  # the centre's distance from the plane (|(cp, sp)| = 1)
    if prisms[j, 0] == BOX:
        half = prisms[j, 3] * abs(sp) + prisms[j, 4] * abs(cp)
    else:
        half = prisms[j, 3]
    return across - half > 1e-9 * (1.0 + abs(ox) + abs(oy) + half)


@kernel
def vertical_fan(px, py, pz, psi, prisms, elevation_cos, elevation_sin, bottom, max_range, out):
    """Each ray of the vertical fan (the cos and sin of its elevation, up positive) in the
    heading's vertical plane: writes its first hit on a prism, the surface or the seabed (capped
    at the range) into ``out``; returns the least hit on a prism alone (the range when none).
    Prisms farther than the range, or clear of the rays' plane, are skipped before any ray is
    cast."""
    cp, sp = math.cos(psi), math.sin(psi)
    for e in range(elevation_cos.shape[0]):
        out[e] = max_range
    for j in range(prisms.shape[0]):
        ox, oy = prisms[j, 1] - px, prisms[j, 2] - py
        hy = prisms[j, 4] if prisms[j, 0] == BOX else prisms[j, 3]
        if max(abs(ox) - prisms[j, 3], abs(oy) - hy) > max_range:  # a bound on the distance
            continue
        if _off_plane(ox, oy, cp, sp, prisms, j):
            continue
        for e in range(elevation_cos.shape[0]):
            ce = elevation_cos[e]
            out[e] = min(out[e], ray_prism(px, py, pz, ce * cp, ce * sp, -elevation_sin[e],
                                           prisms, j))
    least = max_range
    for e in range(elevation_cos.shape[0]):
        least = min(least, out[e])
        dz = -elevation_sin[e]  # depth grows down
        hit = out[e]
        if dz < -TINY:
            hit = min(hit, pz / -dz)
        elif dz > TINY:
            hit = min(hit, (bottom - pz) / dz)
        out[e] = max(min(hit, max_range), 0.0)
    return least


PASS_GRID_M = 0.5  # m, cell of the 3-D channel check (the planar check's is 0.25 m)


@kernel
def clearance_grid(points, prisms):
    """(K,) ``prism_clearance`` of (K, 3) points (x, y, depth)."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = prism_clearance(points[k, 0], points[k, 1], points[k, 2], prisms)
    return out


def passable(config: Config, prisms: np.ndarray, starts: np.ndarray) -> bool:
    """A channel joins every start (A, 3: x, y, depth) to x_goal in 3-D: cells of a
    ``PASS_GRID_M`` grid over the route region (|y| <= layouts.corridor), at depths the set-point
    can command (``three_d.set_point``), whose clearance exceeds the failure distance plus half
    the planar check's channel (``config_checks.channel_width``), 6-connected (the planar
    ``layouts.has_channel`` in one more dimension)."""
    import scipy.ndimage

    from auvpaper.config_checks import channel_width

    t, g = config.three_d, PASS_GRID_M
    xs = np.arange(float(starts[:, 0].min()), config.world.x_goal + g, g)
    ys = np.arange(-config.layouts.corridor, config.layouts.corridor + g / 2, g)
    zs = np.arange(t.set_point[0], t.set_point[1] + g / 2, g)
    grid = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1)
    need = config.termination.obstacle_min + channel_width(config) / 2
    clear = clearance_grid(np.ascontiguousarray(grid.reshape(-1, 3)), prisms)
    free = (clear > need).reshape(grid.shape[:3])
    labels, _ = scipy.ndimage.label(free)
    at_goal = set(np.unique(labels[-1])) - {0}
    for x, y, z in starts:
        i, j = int(round((x - xs[0]) / g)), int(round((y - ys[0]) / g))
        k = int(round((min(max(z, zs[0]), zs[-1]) - zs[0]) / g))
        if not (0 <= j < len(ys)) or labels[i, j, k] not in at_goal:
            return False
    return True


def _inside(points: np.ndarray, prisms: np.ndarray) -> np.ndarray:
    """(K,) points (x, y, depth) inside any prism."""
    x, y, z = points[:, 0:1], points[:, 1:2], points[:, 2:3]
    p = prisms[None]
    depth_in = (p[..., 5] <= z) & (z <= p[..., 6])
    box = (np.abs(x - p[..., 1]) <= p[..., 3]) & (np.abs(y - p[..., 2]) <= p[..., 4])
    cylinder = np.hypot(x - p[..., 1], y - p[..., 2]) <= p[..., 3]
    inside = np.where(p[..., 0] == BOX, box, cylinder) & depth_in
    return inside.any(axis=1) if prisms.size else np.zeros(len(points), bool)


def cast_bruteforce(origin, direction, prisms: np.ndarray, max_range: float,
                    bottom: float | None = None, step: float = 1e-3) -> float:
    """Reference: march the ray from ``origin`` (x, y, depth) along the unit ``direction`` in
    steps of ``step`` m to the first point inside a prism (or above the surface, below the seabed
    when ``bottom`` is given); ``max_range`` when none."""
    t = np.arange(0.0, max_range + step, step)
    points = np.asarray(origin, float) + t[:, None] * np.asarray(direction, float)
    solid = _inside(points, np.asarray(prisms, float).reshape(-1, 7))
    if bottom is not None:
        solid |= (points[:, 2] < 0.0) | (points[:, 2] > bottom)
    hits = np.flatnonzero(solid)
    return float(min(t[hits[0]], max_range)) if hits.size else max_range


def sectors_bruteforce(px, py, pz, psi, prisms, n_rays, span, n_sectors, max_range):
    """Reference for ``horizontal_sectors``: every ray of the fan cast with ``ray_prism``'s
    closed form in NumPy-free Python (slow), then each sector's minimum."""
    hits = []
    for i in range(n_rays):
        theta = psi - span / 2 + i * span / (n_rays - 1)
        d = min([ray_prism(px, py, pz, math.cos(theta), math.sin(theta), 0.0, prisms, j)
                 for j in range(len(prisms))], default=math.inf)
        hits.append(min(d, max_range))
    hits = np.array(hits)
    if (hits == 0.0).any():
        return np.zeros(n_sectors)
    return hits.reshape(n_sectors, -1).min(axis=1)
