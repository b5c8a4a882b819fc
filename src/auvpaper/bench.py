"""Benchmarks that print numbers (never timed unit tests)."""

from __future__ import annotations

import time

import numpy as np

from auvpaper.config import Config
from auvpaper.env.batch import FormationBatch


def bench_env(
    config: Config, num_envs: int, steps: int, task: str = "original", seed: int = 0
) -> dict:
    """Time ``steps`` control steps of ``num_envs`` episodes with uniformly random actions.

    Each step is the full ``FormationBatch.step`` (8 physics substeps, sensors, observations,
    rewards, terminations) followed by ``reset_done`` of the finished rows, as a training loop does.
    One agent-step = one vehicle advanced one control period with its observation and reward.
    The kernels are single-threaded (numba without ``parallel``); compilation is excluded.
    """
    env = FormationBatch(num_envs, task=task, config=config)
    rng = np.random.default_rng(seed)
    lead = rng.integers(0, env.num_actions[0], size=(steps, num_envs))
    follow = rng.integers(0, env.num_actions[1], size=(steps, num_envs))
    env.reset(seed=seed)
    env.step(lead[0], follow[0])  # compile or load every kernel before timing
    env.reset_done(rows=np.ones(num_envs, dtype=bool))
    env.reset(seed=seed)
    agent_steps = 0
    episodes = 0
    start = time.perf_counter()
    for k in range(steps):
        out = env.step(lead[k], follow[k])
        agent_steps += 2 * int(out.active.sum())
        finished = int(out.done.sum())
        episodes += finished
        if finished:
            env.reset_done()
    seconds = time.perf_counter() - start
    return {
        "num_envs": num_envs,
        "steps": steps,
        "task": task,
        "agent_steps": agent_steps,
        "episodes_finished": episodes,
        "seconds": seconds,
        "agent_steps_per_s": agent_steps / seconds,
        "env_steps_per_s": agent_steps / 2 / seconds,
        "threads": 1,
    }


def bench_train(config: Config, episodes: int = 1000, ppo: str = "paper", seed: int = 0) -> dict:
    """Time IPPO training from scratch for ``episodes`` episodes on one thread.

    Episodes are short early in training, so episodes/s depends on the budget; env steps/s and
    the mean episode length are reported beside it.
    """
    import tempfile

    from auvpaper.rl.train import RunSpec, train

    spec = RunSpec(run="bench", seed=seed, ppo=config.ppo_settings(ppo), episodes=episodes,
                   checkpoint_every=episodes + 1)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        curve = train(config, spec, tmp, threads=1)
        seconds = time.perf_counter() - start
    steps = int(curve["length"].sum())
    return {
        "episodes": episodes,
        "ppo": ppo,
        "seconds": seconds,
        "episodes_per_s": episodes / seconds,
        "env_steps_per_s": steps / seconds,
        "mean_length": steps / episodes,
        "num_envs": config.training.num_envs,
        "threads": 1,
    }
