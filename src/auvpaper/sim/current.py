"""Ocean current: bounded first-order Gauss-Markov speed, random direction per episode (SPEC §2).

UUV Simulator's form (dynamics.md §2.4), integrated at the physics step dt:
    V <- clip((1 - dt mu) V + a sqrt(dt / dt_ref) U(-1/2, 1/2), V_min, V_max)
with a the noise amplitude per reference step dt_ref, so the process does not depend on dt.
Random numbers come from a per-episode splitmix64 stream, so an episode is a pure function of its
episode seed, whatever batch it runs in.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from auvpaper._jit import kernel
from auvpaper.config import CurrentConfig

CurrentParams = namedtuple(
    "CurrentParams", ["speed_min", "speed_max", "init_lo", "init_hi", "decay", "noise"]
)

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


def current_params(c: CurrentConfig, dt: float) -> CurrentParams:
    """Per-physics-step coefficients of the Gauss-Markov update."""
    return CurrentParams(
        speed_min=c.speed_min,
        speed_max=c.speed_max,
        init_lo=c.initial_speed[0],
        init_hi=c.initial_speed[1],
        decay=1.0 - dt * c.mu,
        noise=c.noise_amp * math.sqrt(dt / c.noise_reference_step_s),
    )


@kernel
def mix64(z):
    """splitmix64 finaliser: a bijective 64-bit hash."""
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@kernel
def episode_seed(base_seed, row, episode):
    """The seed of episode ``episode`` of batch row ``row`` after ``reset(seed=base_seed)``."""
    z = mix64(np.uint64(base_seed) + _GOLDEN)
    z = mix64(z + np.uint64(row) * _GOLDEN + np.uint64(1))
    return mix64(z + np.uint64(episode) * _GOLDEN + np.uint64(2))


@kernel
def uniform(rng, i):
    """Next U[0, 1) draw of stream ``rng[i]`` (splitmix64), advancing it in place."""
    rng[i] = rng[i] + _GOLDEN
    return float(mix64(rng[i]) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@kernel
def reset_current(rng, i, current, p):
    """Draw an episode's initial current: speed in [init_lo, init_hi], direction in [-pi, pi)."""
    current[i, 0] = p.init_lo + (p.init_hi - p.init_lo) * uniform(rng, i)
    direction = 2.0 * math.pi * uniform(rng, i) - math.pi
    current[i, 1] = math.cos(direction)
    current[i, 2] = math.sin(direction)


@kernel
def step_current(rng, i, current, p):
    """One physics step of the Gauss-Markov speed; returns the current's (vx, vy) in m/s."""
    speed = p.decay * current[i, 0] + p.noise * (uniform(rng, i) - 0.5)
    speed = min(max(speed, p.speed_min), p.speed_max)
    current[i, 0] = speed
    return speed * current[i, 1], speed * current[i, 2]
