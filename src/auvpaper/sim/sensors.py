"""Rangefinder sectors (SPEC §4): M rays over a span S centred on the heading, q sectors.

Ray i points at psi - S/2 + i S/(M-1); sector k (0-based) holds rays k M/q ... (k+1) M/q - 1, so
sector 0 is the right-most. A sector reads the shortest hit of its rays on any circular obstacle,
the range when nothing is hit, and 0 when the vehicle is inside an obstacle.

``sector_distances`` is the analytic form used by the environment: along a ray the hit distance
on a circle grows with the ray's angle from the circle's bearing, so each sector's minimum is at
its ray closest to that bearing. ``sector_distances_bruteforce`` casts all M rays; a property test
checks the two agree to 1e-9 m.

Perturbations (SPEC §12, off by default): ``sector_distances_dropout`` casts the candidate rays
one by one and skips each with probability p (a dropped ray reports no hit); ``add_range_noise``
adds N(0, sigma^2) to each sector distance, clipped to [0, range]. Their draws come from
``auvpaper.sim.noise`` under a key per control step and agent, so a ray is dropped for every
obstacle of that step alike.
"""

from __future__ import annotations

import math

import numpy as np

from auvpaper._jit import kernel
from auvpaper.sim.fastmath import atan2
from auvpaper.sim.noise import gaussian_at, uniform_at


@kernel
def _ray_hit(dist2, radius, phi):
    """Distance along a ray at angle ``phi`` from the bearing of a circle whose centre lies at
    squared distance ``dist2``; inf when the ray misses."""
    dist = math.sqrt(dist2)
    proj = dist * math.cos(phi)
    disc = radius * radius - dist2 * math.sin(phi) ** 2
    if disc < 0.0 or proj <= 0.0:
        return math.inf
    return proj - math.sqrt(disc)


@kernel
def _ray_window(dx, dy, psi, dist, radius, half, step, n_rays):
    """Bearing of a circle's centre from the first ray, wrapped to [half - pi, half + pi), and
    the first and last ray that can hit it (lo > hi when none can)."""
    rel = atan2(dy, dx) - psi + half
    rel = rel - 2.0 * math.pi * math.floor((rel + math.pi - half) / (2.0 * math.pi))
    width = 0.5 * math.pi * radius / dist  # >= asin(radius / dist): a safe angular bound
    lo = int(math.floor((rel - width) / step)) - 1
    hi = int(math.ceil((rel + width) / step)) + 1
    if hi < 0 or lo > n_rays - 1:
        return rel, 1, 0
    return rel, max(lo, 0), min(hi, n_rays - 1)


@kernel
def sector_distances(px, py, psi, obstacles, n_rays, span, n_sectors, max_range, out):
    """Write the ``n_sectors`` sector distances of a vehicle at (px, py, psi) into ``out``; return
    the true clearance (distance from the vehicle to the nearest obstacle surface, m).

    ``obstacles`` is (K, 3) of [x, y, radius].
    """
    for k in range(n_sectors):
        out[k] = max_range
    per_sector = n_rays // n_sectors
    step = span / (n_rays - 1)
    half = 0.5 * span
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    clearance = math.inf
    inside = False
    for j in range(obstacles.shape[0]):
        dx = obstacles[j, 0] - px
        dy = obstacles[j, 1] - py
        radius = obstacles[j, 2]
        dist2 = dx * dx + dy * dy
        dist = math.sqrt(dist2)
        clearance = min(clearance, dist - radius)
        if dist <= radius:
            inside = True
            continue
        if inside or dist - radius > max_range:
            continue
        # entirely behind the vehicle: no ray of a span <= pi can reach it
        if dx * cos_psi + dy * sin_psi < -radius:
            continue
        rel, lo, hi = _ray_window(dx, dy, psi, dist, radius, half, step, n_rays)
        if lo > hi:
            continue
        centre = int(round(rel / step))
        for k in range(lo // per_sector, hi // per_sector + 1):
            first = k * per_sector
            last = first + per_sector - 1
            i = min(max(centre, first), last)
            t = _ray_hit(dist2, radius, i * step - rel)
            if t <= max_range and t < out[k]:
                out[k] = t
    if inside:
        for k in range(n_sectors):
            out[k] = 0.0
    return clearance


@kernel
def sector_distances_dropout(px, py, psi, obstacles, n_rays, span, n_sectors, max_range, key,
                             dropout, out):
    """As ``sector_distances`` (without the clearance), but each ray is dropped with probability
    ``dropout`` (draw ``uniform_at(key, ray) < dropout``) and reports no hit."""
    for k in range(n_sectors):
        out[k] = max_range
    per_sector = n_rays // n_sectors
    step = span / (n_rays - 1)
    half = 0.5 * span
    cos_psi, sin_psi = math.cos(psi), math.sin(psi)
    for j in range(obstacles.shape[0]):
        dx = obstacles[j, 0] - px
        dy = obstacles[j, 1] - py
        radius = obstacles[j, 2]
        dist2 = dx * dx + dy * dy
        dist = math.sqrt(dist2)
        if dist <= radius:
            for k in range(n_sectors):
                out[k] = 0.0
            return
        if dist - radius > max_range or dx * cos_psi + dy * sin_psi < -radius:
            continue
        rel, lo, hi = _ray_window(dx, dy, psi, dist, radius, half, step, n_rays)
        for ray in range(lo, hi + 1):
            if uniform_at(key, ray) < dropout:
                continue
            t = _ray_hit(dist2, radius, ray * step - rel)
            k = ray // per_sector
            if t <= max_range and t < out[k]:
                out[k] = t


@kernel
def add_range_noise(out, key, sigma, max_range):
    """Add N(0, sigma^2) to each sector distance in ``out``, clipped to [0, max_range]."""
    for k in range(out.shape[0]):
        out[k] = min(max(out[k] + sigma * gaussian_at(key, k), 0.0), max_range)


def sector_distances_bruteforce(
    px: float,
    py: float,
    psi: float,
    obstacles: np.ndarray,
    n_rays: int,
    span: float,
    n_sectors: int,
    max_range: float,
    dropped: np.ndarray | None = None,
) -> np.ndarray:
    """Reference: cast every ray against every circle (NumPy), then take each sector's minimum;
    rays of the boolean (M,) mask ``dropped`` report no hit."""
    obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 3)
    if len(obstacles) and np.any(
        np.hypot(obstacles[:, 0] - px, obstacles[:, 1] - py) <= obstacles[:, 2]
    ):
        return np.zeros(n_sectors)
    theta = psi - span / 2 + np.arange(n_rays) * (span / (n_rays - 1))  # (M,)
    ray = np.stack([np.cos(theta), np.sin(theta)], axis=1)  # (M, 2)
    rel = obstacles[:, :2] - np.array([px, py])  # (K, 2)
    proj = ray @ rel.T  # (M, K) distance along the ray to the foot of the centre
    dist2 = np.sum(rel**2, axis=1)  # (K,)
    disc = proj**2 - (dist2 - obstacles[:, 2] ** 2)
    with np.errstate(invalid="ignore"):
        hit = np.where((disc >= 0) & (proj > 0), proj - np.sqrt(np.maximum(disc, 0)), np.inf)
    per_ray = hit.min(axis=1) if hit.shape[1] else np.full(n_rays, np.inf)
    per_ray = np.where(per_ray <= max_range, per_ray, max_range)
    if dropped is not None:
        per_ray = np.where(dropped, max_range, per_ray)
    return per_ray.reshape(n_sectors, -1).min(axis=1)
