"""Benchmarks that print numbers (never timed unit tests)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import AGENTS, EXPERT_KIND, PPO_KINDS, Config, kind_of
from auvpaper.env.batch import FormationBatch


def _warm_up(env: FormationBatch) -> None:
    """Compile or load every kernel (one step and a reset of all rows) so timing excludes it."""
    zeros = np.zeros(env.num_envs, dtype=np.int64)
    env.reset(seed=0)
    env.step(*[zeros] * env.num_agents)
    env.reset_done(rows=np.ones(env.num_envs, dtype=bool))


def _random_actions(num_actions, steps: int, num_envs: int, seed: int) -> list[np.ndarray]:
    """(steps, num_envs) uniformly random action indices per agent (every benchmark's draws)."""
    rng = np.random.default_rng(seed)
    return [rng.integers(0, k, size=(steps, num_envs)) for k in num_actions]


def bench_env(
    config: Config, num_envs: int, steps: int, task: str = "original", seed: int = 0
) -> dict:
    """Time ``steps`` control steps of ``num_envs`` episodes with uniformly random actions, for
    the config's column (``formation.followers``).

    Each step is the full ``FormationBatch.step`` (8 physics substeps, sensors, observations,
    rewards, terminations) followed by ``reset_done`` of the finished rows, as a training loop does.
    One env-step = one row advanced one control period; one agent-step = one vehicle advanced one
    control period with its observation and reward (env-steps x agents), so the time per
    agent-step shows whether the cost per vehicle grows with the column's length.
    The kernels are single-threaded (numba without ``parallel``); compilation is excluded.
    """
    env = FormationBatch(num_envs, task=task, config=config)
    actions = _random_actions(env.num_actions, steps, num_envs, seed)
    _warm_up(env)
    env.reset(seed=seed)
    env_steps = 0
    episodes = 0
    start = time.perf_counter()
    for k in range(steps):
        out = env.step(*(a[k] for a in actions))
        env_steps += int(out.active.sum())
        finished = int(out.done.sum())
        episodes += finished
        if finished:
            env.reset_done()
    seconds = time.perf_counter() - start
    agent_steps = env_steps * env.num_agents
    return {
        "num_envs": num_envs,
        "steps": steps,
        "task": task,
        "model": "three_d" if config.three_d.enabled else config.vehicle.model,
        "followers": env.num_agents - 1,
        "agents": env.num_agents,
        "agent_steps": agent_steps,
        "episodes_finished": episodes,
        "seconds": seconds,
        "agent_steps_per_s": agent_steps / seconds,
        "env_steps_per_s": env_steps / seconds,
        "us_per_agent_step": 1e6 * seconds / agent_steps,
        "threads": 1,
    }


def bench_env_cases(cases: list[tuple[Config, int]], steps: int, task: str = "original",
                    repeats: int = 1) -> list[dict]:
    """``bench_env`` of each (config, num_envs) case, ``repeats`` passes interleaved (every case
    once, then every case again) and the median pass of each kept: on a shared VM one pass can
    be 30 % off while the next is not, so a ratio of single passes measures the machine. Each
    result lists its passes' seconds (``pass_seconds``)."""
    passes = [[bench_env(c, n, steps, task=task) for c, n in cases] for _ in range(repeats)]
    results = []
    for runs in zip(*passes, strict=True):
        median = sorted(runs, key=lambda r: r["seconds"])[(len(runs) - 1) // 2]
        results.append(median | {"repeats": repeats,
                                 "pass_seconds": [r["seconds"] for r in runs]})
    return results


def bench_torchrl(
    config: Config, num_envs: int, steps: int, task: str = "original", seed: int = 0
) -> dict:
    """Time ``steps`` control steps of the batched TorchRL environment (``auvpaper.marl``) with
    the random actions of ``bench_env``, stepped as TorchRL's collectors do
    (``step_and_maybe_reset``: the step, then a reset of the finished envs). One thread."""
    import torch

    from auvpaper.marl.torchrl_env import FormationTorchEnv

    torch.set_num_threads(1)
    env = FormationTorchEnv(num_envs, task=task, config=config)
    actions = [torch.from_numpy(a).unsqueeze(-1) for a in
               _random_actions(env.batch.num_actions, steps, num_envs, seed)]
    _warm_up(env.batch)
    env.set_seed(seed)
    episodes, seconds = _timed_steps(env, env.agents, actions, steps, lambda d: int(d.sum()))
    return {"num_envs": num_envs, "steps": steps, "task": task, "path": "torchrl",
            "episodes_finished": episodes, "seconds": seconds,
            "env_steps_per_s": num_envs * steps / seconds, "threads": 1}


def _timed_steps(env, agents, actions, steps: int, finished) -> tuple[int, float]:
    """Reset a TorchRL env, then time ``steps`` steps of the per-agent ``actions`` (each
    (steps, ...) tensors); ``finished(done)`` counts the episodes a step ended."""
    td = env.reset()
    episodes = 0
    start = time.perf_counter()
    for k in range(steps):
        for agent, a in zip(agents, actions, strict=True):
            td.set((agent, "action"), a[k])
        out, td = env.step_and_maybe_reset(td)
        episodes += finished(out["next", "done"])
    return episodes, time.perf_counter() - start


def bench_pettingzoo_wrapper(
    config: Config, steps: int, task: str = "original", seed: int = 0,
    minimal_infos: bool = False,
) -> dict:
    """Time ``steps`` control steps of one PettingZoo view through TorchRL's
    ``PettingZooWrapper`` (how BenchMARL's PettingZoo tasks run it), stepped like
    ``bench_torchrl``. The wrapper holds one episode, so this is its rate at any number of
    envs stepped one after another. One thread."""
    import torch
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper
    from torchrl.envs.utils import MarlGroupMapType

    from auvpaper.env.pettingzoo_env import parallel_env

    torch.set_num_threads(1)
    view = parallel_env(task=task, config=config, minimal_infos=minimal_infos)
    env = PettingZooWrapper(env=view, categorical_actions=True, seed=seed,
                            group_map=MarlGroupMapType.ONE_GROUP_PER_AGENT)
    actions = [torch.from_numpy(a).unsqueeze(-1) for a in
               _random_actions([view.action_space(a).n for a in view.possible_agents],
                               steps, 1, seed)]
    env.reset()
    env.rollout(3)  # warm-up: kernels and the wrapper's first conversions
    episodes, seconds = _timed_steps(env, view.possible_agents, actions, steps,
                                     lambda d: int(d.any()))
    return {"num_envs": 1, "steps": steps, "task": task,
            "path": "pettingzoo_wrapper_minimal_infos" if minimal_infos else "pettingzoo_wrapper",
            "episodes_finished": episodes, "seconds": seconds,
            "env_steps_per_s": steps / seconds, "threads": 1}


def _bench_demos(config: Config, pairs: int = 4096, seed: int = 0):
    """Demonstrations for a MAGAIL benchmark: random-policy pairs from the environment. Their
    quality does not matter for throughput; the obstacle flag alternates so both of balanced
    sampling's groups exist."""
    from auvpaper.data.demos import Demonstrations

    env = FormationBatch(16, config=config)
    rng = np.random.default_rng(seed)
    out = env.reset(seed=seed)
    obs = []
    while sum(len(o) for o in obs) < pairs:
        obs.append(out.obs)
        out = env.step(*[rng.integers(0, k, 16) for k in env.num_actions])
        if out.done.any():
            out = env.reset_done()
    flat = np.concatenate(obs)[:pairs]  # (M, A, obs)
    m = len(flat)
    return Demonstrations(
        path=Path("<benchmark demonstrations>"),
        obs={a: flat[:, k] for k, a in enumerate(env.agents)},
        actions={a: rng.integers(0, env.num_actions[k], m) for k, a in enumerate(env.agents)},
        rewards={a: np.zeros(m) for a in env.agents},
        obstacle_detected={a: np.arange(m) % 2 == 0 for a in env.agents},
        episode=np.zeros(m, dtype=int), returns=np.zeros((1, env.num_agents)),
        success=np.zeros(1, bool),
        lengths=np.array([m]), attrs={})


def bench_train(config: Config, seeds: int = 1, method: str = "ippo", episodes: int = 300,
                threads: int = 1, warm: bool = True, repeat: int = 1) -> dict:
    """Aggregate training throughput of ``seeds`` runs of ``method`` trained as one group
    (``auvpaper.rl.train.train_group``), ``episodes`` episodes each, from scratch.

    Episodes are short early in training, so episodes/s depends on the budget: compare group
    sizes at the same budget, in one run. Kernel compilation is excluded, as in ``bench_env``:
    the environment's and the learner's kernels are compiled (or loaded) first, by one run of
    a few episodes that is not timed (``warm``; a caller that compiled them already passes
    False). ``repeat``: the fastest of that many timings of the same runs (timeit's rule: on a
    shared machine a slower timing measured the other load, not the training).

    Long because it is a benchmark script's body: warm-up, timing and the report of one
    measurement, read top to bottom."""
    import tempfile

    from auvpaper.rl import discriminator, ppo
    from auvpaper.rl.magail import MagailHook
    from auvpaper.rl.policy import num_actions, obs_size
    from auvpaper.rl.train import RunSpec, train_group

    if repeat > 1:
        timings = [bench_train(config, seeds, method, episodes, threads, warm=warm and i == 0)
                   for i in range(repeat)]
        return {**min(timings, key=lambda r: r["seconds"]), "repeats": repeat}
    m = config.methods[method]
    if m.kind not in PPO_KINDS:
        raise ValueError(f"bench train times IPPO, MAPPO and MAGAIL methods; {method!r} is "
                         f"{m.kind}")
    _warm_up(FormationBatch(1, config=config))
    if warm and episodes > 2:  # the learner's kernels (ppo_update, discriminator_update), untimed
        bench_train(config, 1, method, episodes=2, threads=threads)
    run_seeds = list(range(1, seeds + 1))
    specs = [RunSpec(run=method, seed=s, ppo=config.ppo[m.ppo], episodes=episodes,
                     checkpoint_every=episodes + 1, task=config.training.task,
                     critic=kind_of(m.kind).critic) for s in run_seeds]
    hook = None
    if kind_of(m.kind).imitation:
        demos = _bench_demos(config)
        hook = MagailHook(config, [demos] * seeds, m.sampling, run_seeds,
                          config.training.num_envs)
    timing = {"seconds": 0.0, "run_updates": 0, "discriminator_seconds": 0.0}
    update, disc_update = ppo.update, discriminator.update

    def timed_update(model, optimizer, batch, settings, num_updates, generators):
        t0 = time.perf_counter()
        out = update(model, optimizer, batch, settings, num_updates, generators)
        timing["seconds"] += time.perf_counter() - t0
        timing["run_updates"] += sum(num_updates)
        return out

    def timed_disc_update(*args):
        t0 = time.perf_counter()
        out = disc_update(*args)
        timing["discriminator_seconds"] += time.perf_counter() - t0
        return out

    with tempfile.TemporaryDirectory() as tmp:
        # the benchmark times the PPO and discriminator updates apart
        ppo.update, discriminator.update = timed_update, timed_disc_update
        try:
            start = time.perf_counter()
            curves = train_group(config, specs, [Path(tmp) / f"seed{s}" for s in run_seeds],
                                 threads=threads, hook=hook)
            seconds = time.perf_counter() - start
        finally:
            ppo.update, discriminator.update = update, disc_update
    sizes = [obs_size(config), *config.networks.hidden,
             max(num_actions(config))]
    # forward multiply-adds of the 2 x 2 networks (actor, critic per AUV) on one minibatch;
    # the backward pass costs about twice the forward
    flop = 3 * 4 * config.ppo[m.ppo].minibatch_size * sum(
        2 * a * b for a, b in zip(sizes[:-1], sizes[1:], strict=True))
    steps = int(sum(c["length"].sum() for c in curves))
    total = episodes * seeds
    return {
        "seeds": seeds,
        "method": method,
        "kind": m.kind,
        "episodes_per_run": episodes,
        "seconds": seconds,
        "repeats": 1,
        "episodes_per_s": total / seconds,
        "env_steps_per_s": steps / seconds,
        "mean_length": steps / total,
        "num_envs_per_run": config.training.num_envs,
        "threads": threads,
        "matmul": None if hook is None else hook.matmul,  # the discriminators' products
        "ppo_update_share": timing["seconds"] / seconds,
        "discriminator_share": timing["discriminator_seconds"] / seconds,
        "ppo_update_gflop_per_s": flop * timing["run_updates"] / timing["seconds"] / 1e9,
        "ppo_update_ms_per_run_update": 1e3 * timing["seconds"] / timing["run_updates"],
        "env_steps_per_run": steps / seeds,
        **{f"late_return_{agent}": float(np.mean([late_returns(c, config.agents)[agent]
                                                  for c in curves]))
           for agent in config.agents},
    }


LATE_WINDOW = 6000  # env steps: one batch of BenchMARL's default on-policy collection


def late_returns(curve: pd.DataFrame, agents: tuple[str, ...],
                 window: int = LATE_WINDOW) -> dict[str, float]:
    """Mean return per agent of a learning curve's episodes that ended in its last ``window``
    env steps (what BenchMARL logs as the last iteration's mean episode reward)."""
    late = curve[curve["env_steps"] > curve["env_steps"].max() - window]
    return {agent: float(late[f"return_{agent}"].mean()) for agent in agents}


def bench_benchmarl(config_path: str | None, frames: int, path: str = "batched",
                    task: str = "original", seed: int = 0, algorithm: str = EXPERT_KIND) -> dict:
    """BenchMARL's default IPPO or MAPPO (``algorithm``; its default experiment and MLP settings,
    evaluation off) on the
    formation task for ``frames`` env steps, one thread, through the batched TorchRL environment
    (``path="batched"``) or TorchRL's PettingZooWrapper over the PettingZoo view
    (``"pettingzoo"``, minimal infos); env-steps/s with and without the updates, and the last
    iteration's mean episode return per group."""
    import tempfile

    import torch
    from benchmarl.algorithms import IppoConfig, MappoConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig

    from auvpaper.marl.benchmarl_task import FormationTask, PettingZooViewTaskClass

    if path not in ("batched", "pettingzoo"):
        raise ValueError(f"path must be 'batched' or 'pettingzoo', got {path!r}")
    torch.set_num_threads(1)
    settings = {"config": config_path, "delay_s": None, "infos": False}
    benchmarl_task = (FormationTask[task.upper()].get_task(config=settings) if path == "batched"
                      else PettingZooViewTaskClass(task.upper(), settings))
    with tempfile.TemporaryDirectory() as tmp:
        experiment_config = ExperimentConfig.get_from_yaml()
        experiment_config.max_n_frames = frames
        experiment_config.evaluation = False
        experiment_config.render = False
        experiment_config.loggers = ["csv"]
        experiment_config.save_folder = tmp
        experiment_config.checkpoint_at_end = False
        experiment_config.create_json = False
        algorithms = {"local": IppoConfig, "centralised": MappoConfig}  # by the kind's critic
        experiment = Experiment(task=benchmarl_task,
                                algorithm_config=algorithms[kind_of(algorithm).critic]
                                .get_from_yaml(),
                                model_config=MlpConfig.get_from_yaml(),
                                critic_model_config=MlpConfig.get_from_yaml(), seed=seed,
                                config=experiment_config)
        start = time.perf_counter()
        experiment.run()
        seconds = time.perf_counter() - start
        scalars = next(Path(tmp).glob("*/*/scalars"))

        def column(name: str) -> np.ndarray:
            text = (scalars / f"{name}.csv").read_text().split()
            return np.array([float(line.split(",")[1]) for line in text])

        done = float(column("counters_total_frames")[-1])
        collection_s = float(column("timers_collection_time").sum())
        late = {f"late_return_{agent}":
                float(column(f"collection_{agent}_reward_episode_reward_mean")[-1])
                for agent in AGENTS}
    return {"path": path, "task": task, "frames": done, "seconds": seconds,
            "env_steps_per_s": done / seconds, "collection_env_steps_per_s": done / collection_s,
            "threads": 1, **late}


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
    """Jobs, total and largest wall time, total CPU time (what a job costs whatever else the
    machine runs) and peak memory per rule."""
    g = jobs.groupby("rule").agg(jobs=("job", "count"), total_wall_s=("wall_s", "sum"),
                                 max_wall_s=("wall_s", "max"), total_cpu_s=("cpu_s", "sum"),
                                 peak_rss_mb=("max_rss_mb", "max"))
    return g.sort_values("total_wall_s", ascending=False).reset_index()


def benchmark_tables(root, jobs_csv, rules_csv):
    """Write the per-job and per-rule tables (atomically); return both frames.

    The rule of a job is its folder under ``root`` (``benchmarks/{rule}/{wildcards}.tsv``) or
    the file's name for rules without wildcards. Both name the CPU (``cpu``): the times are
    that machine's, and so is the draw of the study (docs/evaluation.md).
    """
    from auvpaper.io import write_csv
    from auvpaper.pipeline.provenance import cpu_name

    cpu = cpu_name()
    jobs = collect(root).assign(cpu=cpu)
    rules = per_rule(jobs).assign(cpu=cpu)
    for frame, path in ((jobs, jobs_csv), (rules, rules_csv)):
        write_csv(frame, path)
    return jobs, rules


PRODUCT_SHAPES = ((4096, 64, 64), (2048, 256, 256), (512, 128, 128), (128, 64, 64))


def _product_rate(a, b, flops: int, timings: int) -> float:
    """GFLOP/s of ``a @ b``, the median of ``timings`` timings of about 0.1 s each."""
    for _ in range(5):
        a @ b
    reps = max(5, int(2e8 / flops))
    seconds = []
    for _ in range(timings):
        start = time.perf_counter()
        for _ in range(reps):
            a @ b
        seconds.append((time.perf_counter() - start) / reps)
    return flops / float(np.median(seconds)) / 1e9


def bench_products(shapes=None, timings: int = 5) -> list[dict]:
    """fp32 and bf16 matrix products (m x k) @ (k x n) in torch on one thread, GFLOP/s of each
    (``shapes``: ``PRODUCT_SHAPES`` if None): what mixed precision could buy on this CPU
    (CHANGELOG.md, "Mixed precision built")."""
    import torch

    shapes = PRODUCT_SHAPES if shapes is None else shapes

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        rows = []
        for m, k, n in shapes:
            a, b = torch.randn(m, k), torch.randn(k, n)
            flops = 2 * m * k * n
            fp32 = _product_rate(a, b, flops, timings)
            bf16 = _product_rate(a.bfloat16(), b.bfloat16(), flops, timings)
            rows.append({"m": m, "k": k, "n": n, "fp32_gflop_per_s": fp32,
                         "bf16_gflop_per_s": bf16, "bf16_over_fp32": bf16 / fp32})
        return rows
    finally:
        torch.set_num_threads(threads)
