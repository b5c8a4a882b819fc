"""IPPO training of K independent runs at once, with learning curves, snapshots and resume.

A *group* trains the runs of one method (same PPO settings, budget and task) with different
seeds in one process: their networks are stacked on the leading axis of every matrix product
and their environments are blocks of rows of one ``FormationBatch`` (K x ``training.num_envs``).
Nothing is shared between runs: each has its own initial weights, Adam state, learning-rate
schedule, update count, budget, snapshots and random stream (a ``torch.Generator`` seeded with the
run's seed; never torch's global RNG). So a run is a pure function of (config, method, seed): it
gives the same ``curve.csv`` (wall_s aside) and ``final.pt`` alone or in any group.

The update schedule is stated per episode of experience, so it means the same for any number of
parallel environments: after each rollout of ``rollout_steps`` x ``num_envs`` pairs, each run makes
``updates_per_episode`` x (its episodes finished in the rollout, at least 1) minibatch updates.

Outputs per run in its ``out_dir``: ``curve.csv`` (one row per finished training episode,
evaluation-reward returns), ``diagnostics.csv`` (PPO diagnostics per rollout and agent),
``final.pt`` (the final actor-critic), ``snapshots.pt`` (the policy every ``checkpoint_every``
episodes). ``resume.pt`` holds the run's whole state at its last snapshot; a run that finds it
continues from there, in whatever group, and ends as an uninterrupted run would; it is deleted
when the run completes.
"""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from auvpaper import __version__
from auvpaper.config import Config, PPOSettings
from auvpaper.env.batch import AGENTS, FormationBatch
from auvpaper.io import write_csv
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl import kernels, ppo
from auvpaper.rl.networks import resolve_device, run_state, stack_runs
from auvpaper.rl.policy import build_policy, load_policy, policy_meta

log = logging.getLogger(__name__)

CURVE_COLUMNS = ["run", "seed", "episode", "env_steps", "wall_s", "return_leader",
                 "return_follower", "length", "success"]
DIAGNOSTIC_COLUMNS = ["run", "seed", "episodes", "updates", "agent", *ppo.STAT_NAMES]


@dataclass(frozen=True)
class RunSpec:
    """What one training run is: its name, seed, task, PPO settings and budget."""

    run: str
    seed: int
    ppo: PPOSettings
    episodes: int
    checkpoint_every: int
    task: str = "original"


@dataclass
class Rollout:
    """One rollout of a group as a reward hook sees it: pairs flattened over (T, N) per run."""

    obs: torch.Tensor  # (K*A, T*N, obs) normalised observations o_t, rows (run, agent)
    actions: torch.Tensor  # (K*A, T*N) actions a_t
    env_rewards: torch.Tensor  # (K*A, T*N) evaluation rewards
    ended: np.ndarray  # (T, K*N) the episode ended at step t
    episodes: list[int]  # per run: episodes that finished in this rollout
    training: list[bool]  # per run: still training (a finished run takes no more updates)
    steps: int  # T
    num_envs: int  # N, per run


class RewardHook:
    """Where the training rewards come from. The default: the environment's evaluation rewards.

    MAGAIL overrides ``rewards`` with the discriminators' (and trains them there);
    ``run_state``/``load_run_state`` let a hook take part in each run's resume; ``write`` saves a
    run's outputs when it completes.
    """

    def rewards(self, rollout: Rollout) -> torch.Tensor:
        return rollout.env_rewards

    def run_state(self, run: int) -> dict:
        return {}

    def load_run_state(self, run: int, state: dict) -> None:
        return None

    def write(self, run: int, out_dir: Path) -> None:
        return None


@dataclass
class _Run:
    """The per-run bookkeeping of a group (the tensors live stacked in the group)."""

    spec: RunSpec
    out_dir: Path
    generator: torch.Generator
    curve: list[list[float]] = field(default_factory=list)
    diagnostics: list[list] = field(default_factory=list)
    snapshots: list[dict] = field(default_factory=list)
    env_steps: int = 0
    elapsed_before: float = 0.0
    training: bool = True

    @property
    def paths(self) -> dict[str, Path]:
        return {k: self.out_dir / f for k, f in (
            ("curve", "curve.csv"), ("diagnostics", "diagnostics.csv"), ("final", "final.pt"),
            ("snapshots", "snapshots.pt"), ("resume", "resume.pt"))}


class _Progress:
    """A self-overwriting line on a terminal; plain periodic lines in a log file."""

    def __init__(self, total: int, every_s: float, name: str) -> None:
        self.total, self.every_s, self.name = total, every_s, name
        self.tty = sys.stderr.isatty()
        self.last = -1e9

    def __call__(self, done: int, wall: float, recent: np.ndarray, force: bool = False) -> None:
        if done == 0 or (not force and wall - self.last < (0.5 if self.tty else self.every_s)):
            return
        self.last = wall
        mean = recent.mean(axis=0) if len(recent) else np.full(3, np.nan)
        line = (f"{self.name}: {done}/{self.total} episodes, {done / max(wall, 1e-9):.1f} ep/s, "
                f"last 100 per run: leader {mean[0]:.1f}, follower {mean[1]:.1f}, "
                f"success {mean[2]:.2f}")
        if self.tty:
            print("\r" + line, end="\n" if force else "", file=sys.stderr, flush=True)
        else:
            print(line, file=sys.stderr, flush=True)


def _check_group(specs: list[RunSpec], out_dirs: list) -> None:
    if not specs:
        raise ValueError("a training group needs at least one run")
    if len(out_dirs) != len(specs):
        raise ValueError(f"{len(specs)} runs but {len(out_dirs)} output folders")
    first = specs[0]
    for s in specs[1:]:
        if (s.run, s.ppo, s.episodes, s.checkpoint_every, s.task) != (
                first.run, first.ppo, first.episodes, first.checkpoint_every, first.task):
            raise ValueError(f"runs of one group must share method, PPO settings, budget and "
                             f"task: {s.run!r} seed {s.seed} differs from {first.run!r}")
    seeds = [s.seed for s in specs]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds of one group must differ, got {seeds}")


def train_group(
    config: Config,
    specs: list[RunSpec],
    out_dirs: list[str | Path],
    threads: int = 1,
    hook: RewardHook | None = None,
    interrupt_after_snapshots: int | None = None,
) -> list[pd.DataFrame]:
    """Train K runs of one method at once; return their learning curves (also written to each
    run's ``curve.csv``). ``interrupt_after_snapshots`` stops the group (KeyboardInterrupt) after
    that many snapshots in this call, over all runs: the resume tests use it."""
    _check_group(specs, out_dirs)
    torch.set_num_threads(threads)
    kernels.limit_blas_threads(threads)  # the compiled updates' BLAS, like torch's threads
    hook = hook or RewardHook()
    settings, tr = specs[0].ppo, config.training
    device = resolve_device(tr.device)
    k_runs, n, steps, a_n = len(specs), tr.num_envs, tr.rollout_steps, len(AGENTS)
    runs = [_Run(s, Path(d), torch.Generator().manual_seed(s.seed))
            for s, d in zip(specs, out_dirs, strict=True)]
    env = FormationBatch(k_runs * n, task=specs[0].task, config=config)
    singles = [build_policy(config, generator=r.generator).state_dict() for r in runs]
    model = build_policy(config, runs=k_runs)
    model.load_state_dict(stack_runs(singles))
    model.to(device)
    optimizer = ppo.make_optimizer(model, settings, runs=k_runs)
    obs_now = env.reset(seed=[s.seed for s in specs]).obs_norm  # (K*N, A, obs)
    running = np.zeros((k_runs * n, a_n))
    meta_policy = policy_meta(config)

    for j, r in enumerate(runs):
        r.out_dir.mkdir(parents=True, exist_ok=True)
        if r.paths["resume"].exists():
            rows = slice(j * n, (j + 1) * n)
            state = ckpt.load(r.paths["resume"], required=("model", "optimizer", "env", "run"))
            if state["run"] != r.spec.run or state["seed"] != r.spec.seed:
                raise ckpt.CheckpointError(
                    f"{r.paths['resume']} belongs to run {state['run']!r} seed {state['seed']}, "
                    f"not {r.spec.run!r} seed {r.spec.seed}")
            group_state = model.state_dict()
            merged = stack_runs([state["model"] if i == j else run_state(group_state, k_runs, i)
                                 for i in range(k_runs)])
            model.load_state_dict(merged)
            optimizer.load_run_state(j, state["optimizer"])
            r.generator.set_state(state["generator"])
            env.set_state(ckpt.from_storable(state["env"]), rows=rows)
            obs_now[rows] = state["obs_now"].numpy()
            running[rows] = state["running"].numpy()
            r.curve = state["curve"].tolist()
            r.diagnostics = state["diagnostics"]
            r.snapshots = state["snapshots"]
            r.env_steps = int(state["env_steps"])
            r.elapsed_before = float(state["elapsed"])
            hook.load_run_state(j, state.get("hook", {}))
            log.info("%s seed %d: resumed at %d episodes", r.spec.run, r.spec.seed, len(r.curve))

    budget = specs[0].episodes
    seeds_text = ",".join(str(s.seed) for s in specs)
    progress = _Progress(budget * k_runs, tr.log_every_s, f"{specs[0].run} seeds {seeds_text}")
    start = time.perf_counter()
    snapshots_this_call = 0
    obs_buf = np.zeros((steps, k_runs * n, a_n, env.obs_size), dtype=np.float32)
    next_buf = np.zeros_like(obs_buf)
    act_buf = np.zeros((steps, k_runs * n, a_n), dtype=np.int64)
    logp_buf = np.zeros((steps, k_runs * n, a_n), dtype=np.float32)
    rew_buf = np.zeros((steps, k_runs * n, a_n))
    term_buf = np.zeros((steps, k_runs * n))
    end_buf = np.zeros((steps, k_runs * n))
    idle = torch.zeros(a_n, n)
    frames: dict[int, pd.DataFrame] = {}

    def stacked(buf: np.ndarray) -> torch.Tensor:
        """(T, K*N, A, ...) -> (K*A, T*N, ...), rows (run, agent)."""
        t = torch.as_tensor(buf).reshape(steps, k_runs, n, a_n, *buf.shape[3:])
        t = t.permute(1, 3, 0, 2, *range(4, t.dim()))
        return t.reshape(k_runs * a_n, steps * n, *buf.shape[3:]).to(device)

    while any(r.training for r in runs):
        finished = [0] * k_runs
        for t in range(steps):
            uniform = torch.cat([torch.rand(a_n, n, generator=r.generator) if r.training else idle
                                 for r in runs])  # (K*A, N)
            obs_t = torch.as_tensor(obs_now, dtype=torch.float32).reshape(
                k_runs, n, a_n, -1).transpose(1, 2).reshape(k_runs * a_n, n, -1)
            actions, logp = model.sample(obs_t.to(device), uniform.to(device))
            actions_np = actions.cpu().numpy().reshape(k_runs, a_n, n).transpose(1, 0, 2)
            actions_np = actions_np.reshape(a_n, k_runs * n)
            out = env.step(actions_np[0], actions_np[1])
            obs_buf[t] = obs_now
            next_buf[t] = out.obs_norm  # final observation for rows that just ended
            act_buf[t] = actions_np.T
            logp_buf[t] = logp.cpu().numpy().reshape(k_runs, a_n, n).transpose(0, 2, 1).reshape(
                k_runs * n, a_n)
            rew_buf[t] = out.reward
            term_buf[t] = out.terminated
            end_buf[t] = out.done
            running += out.reward
            for r in runs:
                r.env_steps += n if r.training else 0
            if out.done.any():
                now = time.perf_counter() - start
                for i in np.flatnonzero(out.done):
                    j = i // n
                    r = runs[j]
                    if r.training:
                        r.curve.append([len(r.curve) + 1, r.env_steps, now + r.elapsed_before,
                                        running[i, 0], running[i, 1], int(out.steps[i]),
                                        bool(out.success[i])])
                        finished[j] += 1
                    running[i] = 0.0
                obs_now = env.reset_done().obs_norm
            else:
                obs_now = out.obs_norm
        # ---- advantages, all runs and agents at once: tensors (K*A, T*N, ...)
        flat, flat_next = stacked(obs_buf), stacked(next_buf)
        with torch.no_grad():
            values = model.value(flat).reshape(k_runs, a_n, steps, n).cpu().numpy()
            next_values = model.value(flat_next).reshape(k_runs, a_n, steps, n).cpu().numpy()
        acts = stacked(act_buf)
        env_rewards = stacked(rew_buf.astype(np.float32))
        training = [r.training for r in runs]
        rewards = hook.rewards(Rollout(flat, acts, env_rewards, end_buf.copy(), finished,
                                       training, steps, n))
        rewards = rewards.reshape(k_runs, a_n, steps, n).cpu().numpy()
        per_t = (2, 0, 1, 3)  # (K, A, T, N) -> (T, K, A, N)
        ends = (term_buf.reshape(steps, k_runs, 1, n), end_buf.reshape(steps, k_runs, 1, n))
        adv = ppo.gae(rewards.transpose(per_t), values.transpose(per_t),
                      next_values.transpose(per_t), *ends, settings.gamma,
                      settings.gae_lambda).transpose(1, 2, 0, 3)  # (K, A, T, N)
        batch = ppo.Batch(
            obs=flat,
            actions=acts,
            logp=stacked(logp_buf),
            advantages=torch.as_tensor(adv.reshape(k_runs * a_n, -1), dtype=torch.float32,
                                       device=device),
            returns=torch.as_tensor((adv + values).reshape(k_runs * a_n, -1),
                                    dtype=torch.float32, device=device),
        )
        for j, r in enumerate(runs):
            if settings.anneal_lr:
                optimizer.lr[j] = settings.learning_rate * max(0.0, 1.0 - len(r.curve) / budget)
        counts = [settings.updates_per_episode * max(1, f) if r.training else 0
                  for f, r in zip(finished, runs, strict=True)]
        stats = ppo.update(model, optimizer, batch, settings, counts,
                           [r.generator for r in runs]).numpy()
        wall = time.perf_counter() - start
        for j, r in enumerate(runs):
            if not r.training:
                continue
            for a, agent in enumerate(AGENTS):
                r.diagnostics.append([r.spec.run, r.spec.seed, len(r.curve), counts[j], agent,
                                      *stats[j * a_n + a].tolist()])
            # ---- snapshots and the resume state at every checkpoint_every boundary
            due = min(len(r.curve), budget) // r.spec.checkpoint_every
            if due > len(r.snapshots) and len(r.curve) < budget:
                rows = slice(j * n, (j + 1) * n)
                model_j = run_state(model.state_dict(), k_runs, j)
                r.snapshots.append({"episode": len(r.curve), "env_steps": r.env_steps,
                                    "model": {k: v.cpu() for k, v in model_j.items()}})
                ckpt.save(r.paths["resume"], {
                    "run": r.spec.run, "seed": r.spec.seed, "model": model_j,
                    "optimizer": optimizer.run_state(j), "generator": r.generator.get_state(),
                    "env": ckpt.to_storable(env.get_state(rows=rows)),
                    "obs_now": torch.from_numpy(obs_now[rows].copy()),
                    "running": torch.from_numpy(running[rows].copy()),
                    "curve": torch.tensor(r.curve, dtype=torch.float64),
                    "diagnostics": r.diagnostics, "snapshots": r.snapshots,
                    "env_steps": r.env_steps, "elapsed": wall + r.elapsed_before,
                    "hook": hook.run_state(j),
                })
                snapshots_this_call += 1
            if len(r.curve) >= budget:
                frames[j] = _finish(config, r, run_state(model.state_dict(), k_runs, j),
                                    wall + r.elapsed_before, meta_policy)
                hook.write(j, r.out_dir)
                r.paths["resume"].unlink(missing_ok=True)
                r.training = False
        recent = np.array([row[3:5] + [row[6]] for r in runs for row in r.curve[-100:]],
                          dtype=float)
        progress(sum(min(len(r.curve), budget) for r in runs), wall, recent,
                 force=not any(r.training for r in runs))
        if interrupt_after_snapshots is not None and \
                snapshots_this_call >= interrupt_after_snapshots:
            raise KeyboardInterrupt(f"stopped after {snapshots_this_call} snapshots (test hook)")
    return [frames[j] for j in range(k_runs)]


def _finish(config: Config, r: _Run, final_state: dict, wall: float,
            meta_policy: dict) -> pd.DataFrame:
    """Write one completed run's curve, diagnostics, snapshots and final policy."""
    curve = r.curve[: r.spec.episodes]
    frame = pd.DataFrame(curve, columns=CURVE_COLUMNS[2:])
    frame.insert(0, "seed", r.spec.seed)
    frame.insert(0, "run", r.spec.run)
    for column, kind in (("episode", int), ("env_steps", int), ("length", int),
                         ("success", bool)):
        frame[column] = frame[column].astype(kind)
    meta = {"run": r.spec.run, "seed": r.spec.seed, "task": r.spec.task, "ppo": r.spec.ppo.name,
            "episodes": len(frame), "env_steps": r.env_steps, "wall_s": wall,
            "package_version": __version__, "config_sha256": config.sha256(),
            "policy": meta_policy}
    final_state = {k: v.cpu() for k, v in final_state.items()}
    snapshots = r.snapshots + [{"episode": len(frame), "env_steps": r.env_steps,
                                "model": final_state}]
    ckpt.save(r.paths["snapshots"], {"meta": meta, "snapshots": snapshots})
    ckpt.save(r.paths["final"], {"meta": meta, "model": final_state})
    write_csv(pd.DataFrame(r.diagnostics, columns=DIAGNOSTIC_COLUMNS), r.paths["diagnostics"])
    write_csv(frame, r.paths["curve"])
    return frame


def train(config: Config, spec: RunSpec, out_dir: str | Path, threads: int = 1,
          hook: RewardHook | None = None,
          interrupt_after_snapshots: int | None = None) -> pd.DataFrame:
    """One run on its own: a group of one."""
    return train_group(config, [spec], [out_dir], threads, hook, interrupt_after_snapshots)[0]


load_model = load_policy  # the name the scripts and tests use
