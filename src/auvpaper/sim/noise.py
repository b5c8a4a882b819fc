"""Counter-based random draws for the sensor and communication perturbations (SPEC §12).

A draw is a hash of (episode seed, stream, control step, agent, index), not the next number of a
stream, so the perturbations keep no state of their own, never advance the current's stream, and
a perturbation that is off draws nothing: nominal episodes stay the same bit for bit. Each
perturbation has its own stream number, so switching one on leaves the others' draws unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from auvpaper._jit import kernel
from auvpaper.sim.current import mix64

RANGE_NOISE, RAY_DROPOUT, PACKET_LOSS = 1, 2, 3  # stream numbers
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)


@kernel
def draw_key(seed, stream, step, agent):
    """The key of one (episode, stream, control step, agent): the root of that step's draws."""
    z = mix64(np.uint64(seed) ^ (np.uint64(stream) * _GOLDEN))
    z = mix64(z + np.uint64(step) * _GOLDEN + np.uint64(1))
    return mix64(z + np.uint64(agent) * _GOLDEN + np.uint64(2))


@kernel
def uniform_at(key, index):
    """U[0, 1) draw number ``index`` under ``key``."""
    z = mix64(key + (np.uint64(index) + np.uint64(1)) * _GOLDEN)
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@kernel
def gaussian_at(key, index):
    """N(0, 1) draw number ``index`` under ``key`` (Box-Muller on draws 2 index, 2 index + 1)."""
    u1 = 1.0 - uniform_at(key, 2 * index)  # in (0, 1]: log stays finite
    u2 = uniform_at(key, 2 * index + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)
