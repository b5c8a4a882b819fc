"""A digest of the environment's episodes, for telling whether a change of the simulator or the
environment moved any number (``auvpaper digest``): run it in two checkouts on one machine and
compare. Random actions under a delay and packet loss, so that the delayed reads, the sensors,
rewards and terminations all enter it. Fast math makes the compiled kernels' last bits depend
on the CPU's code generation, so a digest is compared on one machine, never stored."""

from __future__ import annotations

import hashlib

import numpy as np

from auvpaper.config import Config
from auvpaper.env.batch import FormationBatch


def episode_digest(config: Config, task: str, num_envs: int = 8, steps: int = 60,
                   seed: int = 3) -> str:
    """Hex digest of ``steps`` control steps of ``num_envs`` episodes of ``task`` with random
    actions (drawn from a stream fixed apart from ``seed``): each step's observations and
    received predecessor positions, then its rewards, the bits each agent met and the tracking
    errors. Finished rows are not reset, so each row is one episode from ``seed``."""
    env = FormationBatch(num_envs, task, config)
    h = hashlib.blake2b(digest_size=16)
    out = env.reset(seed)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        for a in (out.obs, out.received):
            h.update(np.ascontiguousarray(a).tobytes())
        out = env.step(*[rng.integers(0, n, num_envs) for n in env.num_actions])
        for a in (out.reward, out.agent_reason, out.tracking_error):
            h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()
