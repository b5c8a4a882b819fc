"""Benchmarks that print numbers (never timed unit tests)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.env.batch import FormationBatch


def _warm_up(env: FormationBatch) -> None:
    """Compile or load every kernel (one step and a reset of all rows) so timing excludes it."""
    zeros = np.zeros(env.num_envs, dtype=np.int64)
    env.reset(seed=0)
    env.step(zeros, zeros)
    env.reset_done(rows=np.ones(env.num_envs, dtype=bool))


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
    _warm_up(env)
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
    the mean episode length are reported beside it. Kernel compilation is excluded, as in
    ``bench_env`` (a cold numba cache would otherwise cost ~15 s of a ~25 s run).
    """
    import tempfile

    from auvpaper.rl.train import RunSpec, train

    _warm_up(FormationBatch(1, config=config))
    spec = RunSpec(run="bench", seed=seed, ppo=config.ppo[ppo], episodes=episodes,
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


# ----------------------------------------------------------------------------- Snakemake benchmarks
def collect(root: str | os.PathLike = "benchmarks") -> pd.DataFrame:
    """One row per benchmark file: job (path without suffix), rule (first part), wall_s,
    max_rss_mb, cpu_s; sorted by wall time."""
    root = Path(root)
    rows = []
    for path in sorted(root.rglob("*.tsv")):
        t = pd.read_csv(path, sep="\t")
        job = path.relative_to(root).with_suffix("").as_posix()
        rule = job.split("/")[0] if "/" in job else job
        rows.append({"job": job, "rule": rule, "wall_s": float(t["s"].iloc[0]),
                     "max_rss_mb": float(t["max_rss"].iloc[0]),
                     "cpu_s": float(t["cpu_time"].iloc[0])})
    frame = pd.DataFrame(rows, columns=["job", "rule", "wall_s", "max_rss_mb", "cpu_s"])
    return frame.sort_values("wall_s", ascending=False, ignore_index=True)


def per_rule(jobs: pd.DataFrame) -> pd.DataFrame:
    """Jobs, total and largest wall time, and peak memory per rule."""
    g = jobs.groupby("rule").agg(jobs=("job", "count"), total_wall_s=("wall_s", "sum"),
                                 max_wall_s=("wall_s", "max"), peak_rss_mb=("max_rss_mb", "max"))
    return g.sort_values("total_wall_s", ascending=False).reset_index()


def benchmark_tables(root, jobs_csv, rules_csv):
    """Write the per-job and per-rule tables (atomically); return both frames.

    The rule of a job is its folder under ``root`` (``benchmarks/{rule}/{wildcards}.tsv``) or
    the file's name for rules without wildcards.
    """
    from auvpaper.io import atomic_path

    jobs = collect(root)
    rules = per_rule(jobs)
    for frame, path in ((jobs, jobs_csv), (rules, rules_csv)):
        with atomic_path(path) as tmp:
            frame.to_csv(tmp, index=False, float_format="%.6g")
    return jobs, rules
