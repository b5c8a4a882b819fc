"""PPO training of K independent runs at once (IPPO, MAPPO's centralised critics, the experts,
and MAGAIL's policies, whose rewards a hook gives), with learning curves, snapshots and resume.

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
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from auvpaper import __version__
from auvpaper.config import AGENTS, Config, PPOSettings
from auvpaper.env.batch import FormationBatch
from auvpaper.io import write_csv
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl import kernels, ppo
from auvpaper.rl.networks import (
    ActorCritic,
    centralised_state,
    decentralised_state,
    joint_observations,
    resolve_device,
    with_actors,
)
from auvpaper.rl.optim import StackedAdam
from auvpaper.rl.policy import build_policy, policy_meta
from auvpaper.rl.stacking import run_state, stack_runs

log = logging.getLogger(__name__)



def curve_columns(agents: tuple[str, ...]) -> list[str]:
    """The learning curve's columns: one evaluation-reward return per agent."""
    return ["run", "seed", "episode", "env_steps", "wall_s", *(f"return_{a}" for a in agents),
            "length", "success"]


CURVE_COLUMNS = curve_columns(AGENTS)  # the paper's setting (one follower)
DIAGNOSTIC_COLUMNS = ["run", "seed", "episodes", "updates", "agent", *ppo.STAT_NAMES]


@dataclass(frozen=True)
class RunSpec:
    """What one training run is: its name, seed, task, PPO settings and budget."""

    run: str
    seed: int
    ppo: PPOSettings
    episodes: int
    checkpoint_every: int
    task: str = "original"  # the pipeline's runs: config training.task
    critic: str = "local"  # "centralised": MAPPO's critics on every agent's observation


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


@dataclass
class _Buffers:
    """One rollout's pairs in step order, (T, K*N, A, ...), refilled by every rollout."""

    obs: np.ndarray  # (T, K*N, A, obs) normalised o_t
    next_obs: np.ndarray  # o_{t+1}, or the final observation of a row that ended at t
    actions: np.ndarray  # (T, K*N, A)
    logp: np.ndarray  # (T, K*N, A) log-probabilities of the actions
    rewards: np.ndarray  # (T, K*N, A) evaluation rewards
    terminated: np.ndarray  # (T, K*N) failure or goal at t
    ended: np.ndarray  # (T, K*N) the episode ended at t (terminated or truncated)

    @classmethod
    def empty(cls, steps: int, rows: int, agents: int, obs_size: int) -> _Buffers:
        obs = np.zeros((steps, rows, agents, obs_size), dtype=np.float32)
        return cls(obs=obs, next_obs=np.zeros_like(obs),
                   actions=np.zeros((steps, rows, agents), dtype=np.int64),
                   logp=np.zeros((steps, rows, agents), dtype=np.float32),
                   rewards=np.zeros((steps, rows, agents)), terminated=np.zeros((steps, rows)),
                   ended=np.zeros((steps, rows)))

    @property
    def steps(self) -> int:
        return self.obs.shape[0]


@dataclass
class _Group:
    """What the K runs of a group share: stacked policies and optimiser, the environments
    (run j's are rows ``rows(j)``), the episodes in progress and the rollout buffers."""

    config: Config
    runs: list[_Run]
    settings: PPOSettings
    device: torch.device
    env: FormationBatch
    model: ActorCritic
    optimizer: StackedAdam
    obs_now: np.ndarray  # (K*N, A, obs) the observations the next step acts on
    running: np.ndarray  # (K*N, A) evaluation-reward returns of the episodes in progress
    buffers: _Buffers
    num_envs: int  # N, per run
    start: float = 0.0  # perf_counter at the start of this call's training

    @property
    def centralised(self) -> bool:
        return self.runs[0].spec.critic == "centralised"

    def inputs(self, obs: np.ndarray) -> np.ndarray:
        """The networks' input for local observations (..., A, q): MAPPO's joint ones."""
        return joint_observations(obs) if self.centralised else obs

    def exported(self, state: dict) -> dict:
        """A run's state as the policy evaluation loads (MAPPO's: decentralised)."""
        if not self.centralised:
            return state
        return decentralised_state(state, self.env.num_agents, self.env.obs_size)

    @property
    def budget(self) -> int:
        return self.runs[0].spec.episodes

    def rows(self, j: int) -> slice:
        """Run j's environment rows."""
        return slice(j * self.num_envs, (j + 1) * self.num_envs)

    def stacked(self, buf: np.ndarray) -> torch.Tensor:
        """(T, K*N, A, ...) -> (K*A, T*N, ...) on the group's device, rows (run, agent)."""
        steps, k_runs, n, a_n = buf.shape[0], len(self.runs), self.num_envs, self.env.num_agents
        t = torch.as_tensor(buf).reshape(steps, k_runs, n, a_n, *buf.shape[3:])
        t = t.permute(1, 3, 0, 2, *range(4, t.dim()))
        return t.reshape(k_runs * a_n, steps * n, *buf.shape[3:]).to(self.device)


class _Progress:
    """A self-overwriting line on a terminal; plain periodic lines in a log file."""

    def __init__(self, total: int, every_s: float, name: str, agents: tuple[str, ...]) -> None:
        self.total, self.every_s, self.name, self.agents = total, every_s, name, agents
        self.tty = sys.stderr.isatty()
        self.last = -1e9

    def __call__(self, done: int, wall: float, recent: np.ndarray, force: bool = False) -> None:
        if done == 0 or (not force and wall - self.last < (0.5 if self.tty else self.every_s)):
            return
        self.last = wall
        mean = recent.mean(axis=0) if len(recent) else np.full(len(self.agents) + 1, np.nan)
        returns = ", ".join(f"{a} {m:.1f}" for a, m in zip(self.agents, mean, strict=False))
        line = (f"{self.name}: {done}/{self.total} episodes, {done / max(wall, 1e-9):.1f} ep/s, "
                f"last 100 per run: {returns}, success {mean[-1]:.2f}")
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
        if (s.run, s.ppo, s.episodes, s.checkpoint_every, s.task, s.critic) != (
                first.run, first.ppo, first.episodes, first.checkpoint_every, first.task,
                first.critic):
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
    on_checkpoint: Callable[[RunSpec], None] | None = None,
    initial: list[dict] | None = None,
) -> list[pd.DataFrame]:
    """Train K runs of one method at once; return their learning curves (also written to each
    run's ``curve.csv``). ``initial[j]``: a policy state dict whose actors run j starts from
    (its critics are its own fresh ones). ``on_checkpoint(spec)`` is called after each resume
    state is written (the resume tests raise KeyboardInterrupt from it to cut a group short)."""
    _check_group(specs, out_dirs)
    torch.set_num_threads(threads)
    kernels.limit_blas_threads(threads)  # the compiled updates' BLAS, like torch's threads
    hook = hook or RewardHook()
    group = _start(config, specs, out_dirs, initial)
    for j, r in enumerate(group.runs):
        if r.paths["resume"].exists():
            _resume(group, j, hook)
    seeds_text = ",".join(str(s.seed) for s in specs)
    progress = _Progress(group.budget * len(specs), config.training.log_every_s,
                         f"{specs[0].run} seeds {seeds_text}", group.env.agents)
    group.start = time.perf_counter()
    frames: dict[int, pd.DataFrame] = {}
    rise = config.three_d.obstacle_rise if config.three_d.enabled else None
    while any(r.training for r in group.runs):
        if rise is not None:  # the curriculum of SPEC §14: the obstacles grow to their place
            group.env.raise_obstacles(obstacle_height(group, rise))
        finished = _rollout(group)
        batch = _advantages(group, finished, hook)
        _update(group, batch, finished)
        wall = time.perf_counter() - group.start
        for j, r in enumerate(group.runs):
            if r.training and _checkpoint_due(r, group.budget):
                _checkpoint(group, j, hook, wall)
                if on_checkpoint is not None:
                    on_checkpoint(r.spec)
            if r.training and len(r.curve) >= group.budget:
                frames[j] = _finish(group, j, wall + r.elapsed_before)
                hook.write(j, r.out_dir)
                r.paths["resume"].unlink(missing_ok=True)
                r.training = False
        _report(progress, group, wall)
    return [frames[j] for j in range(len(specs))]


def obstacle_height(group: _Group, rise) -> float:
    """The training task's obstacle height for the next rollout (``three_d.obstacle_rise``):
    the runs' env steps (equal: a group's runs step together, so the split into groups does
    not change it) over ``fraction`` x the episode budget x ``episode_steps``, at most 1."""
    steps = min(r.env_steps for r in group.runs if r.training)
    return min(1.0, steps / (rise.fraction * group.budget * rise.episode_steps))


def _start(config: Config, specs: list[RunSpec], out_dirs: list[str | Path],
           initial: list[dict] | None = None) -> _Group:
    """A group from scratch: each run's initial weights from its own generator (its actors
    from ``initial[j]`` if given), stacked; the environments reset with the runs' seeds."""
    tr = config.training
    device = resolve_device(tr.device)
    k_runs, n, a_n = len(specs), tr.num_envs, len(config.agents)
    runs = [_Run(s, Path(d), torch.Generator().manual_seed(s.seed))
            for s, d in zip(specs, out_dirs, strict=True)]
    for r in runs:
        r.out_dir.mkdir(parents=True, exist_ok=True)
    env = FormationBatch(k_runs * n, task=specs[0].task, config=config)
    singles = [build_policy(config, generator=r.generator).state_dict() for r in runs]
    if initial is not None:
        singles = [with_actors(s, init, a_n) for s, init in zip(singles, initial, strict=True)]
    centralised = specs[0].critic == "centralised"
    if centralised:
        singles = [centralised_state(s, a_n, a_n * env.obs_size, r.generator)
                   for s, r in zip(singles, runs, strict=True)]
    model = build_policy(config, runs=k_runs, centralised=centralised)
    model.load_state_dict(stack_runs(singles))
    model.to(device)
    optimizer = ppo.make_optimizer(model, specs[0].ppo, runs=k_runs)
    obs_now = env.reset(seed=[s.seed for s in specs]).obs_norm  # (K*N, A, obs)
    return _Group(config=config, runs=runs, settings=specs[0].ppo, device=device, env=env,
                  model=model, optimizer=optimizer, obs_now=obs_now,
                  running=np.zeros((k_runs * n, a_n)),
                  buffers=_Buffers.empty(tr.rollout_steps, k_runs * n, a_n, env.obs_size),
                  num_envs=n)


def _resume(group: _Group, j: int, hook: RewardHook) -> None:
    """Put run j back where its ``resume.pt`` left it: weights, Adam state, generator,
    environments, episodes in progress, curve and the hook's state."""
    r, rows, k_runs = group.runs[j], group.rows(j), len(group.runs)
    state = ckpt.load(r.paths["resume"], required=("model", "optimizer", "env", "run"))
    if state["run"] != r.spec.run or state["seed"] != r.spec.seed:
        raise ckpt.CheckpointError(
            f"{r.paths['resume']} belongs to run {state['run']!r} seed {state['seed']}, "
            f"not {r.spec.run!r} seed {r.spec.seed}")
    group_state = group.model.state_dict()
    group.model.load_state_dict(stack_runs([
        state["model"] if i == j else run_state(group_state, k_runs, i) for i in range(k_runs)]))
    group.optimizer.load_run_state(j, state["optimizer"])
    r.generator.set_state(state["generator"])
    group.env.set_state(ckpt.from_storable(state["env"]), rows=rows)
    group.obs_now[rows] = state["obs_now"].numpy()
    group.running[rows] = state["running"].numpy()
    r.curve = state["curve"].tolist()
    r.diagnostics = state["diagnostics"]
    r.snapshots = state["snapshots"]
    r.env_steps = int(state["env_steps"])
    r.elapsed_before = float(state["elapsed"])
    hook.load_run_state(j, state.get("hook", {}))
    log.info("%s seed %d: resumed at %d episodes", r.spec.run, r.spec.seed, len(r.curve))


def _rollout(group: _Group) -> list[int]:
    """``rollout_steps`` steps of every environment into the group's buffers; each episode that
    ends goes on its run's curve. Returns the episodes each run finished (a finished run's rows
    keep stepping, without random draws, and count for nothing)."""
    g, buf, env, runs = group, group.buffers, group.env, group.runs
    k_runs, n, a_n = len(runs), g.num_envs, env.num_agents
    idle = torch.zeros(a_n, n)
    finished = [0] * k_runs
    for t in range(buf.steps):
        uniform = torch.cat([torch.rand(a_n, n, generator=r.generator) if r.training else idle
                             for r in runs])  # (K*A, N)
        obs_t = torch.as_tensor(g.inputs(g.obs_now), dtype=torch.float32).reshape(
            k_runs, n, a_n, -1).transpose(1, 2).reshape(k_runs * a_n, n, -1)
        actions, logp = g.model.sample(obs_t.to(g.device), uniform.to(g.device))
        actions_np = actions.cpu().numpy().reshape(k_runs, a_n, n).transpose(1, 0, 2)
        actions_np = actions_np.reshape(a_n, k_runs * n)
        out = env.step(*actions_np)
        buf.obs[t] = g.obs_now
        buf.next_obs[t] = out.obs_norm  # final observation for rows that just ended
        buf.actions[t] = actions_np.T
        buf.logp[t] = logp.cpu().numpy().reshape(k_runs, a_n, n).transpose(0, 2, 1).reshape(
            k_runs * n, a_n)
        buf.rewards[t] = out.reward
        buf.terminated[t] = out.terminated
        buf.ended[t] = out.done
        g.running += out.reward
        for r in runs:
            r.env_steps += n if r.training else 0
        if out.done.any():
            now = time.perf_counter() - g.start
            for i in np.flatnonzero(out.done):
                j = i // n
                r = runs[j]
                if r.training:
                    r.curve.append([len(r.curve) + 1, r.env_steps, now + r.elapsed_before,
                                    *g.running[i], int(out.steps[i]), bool(out.success[i])])
                    finished[j] += 1
                g.running[i] = 0.0
            g.obs_now = env.reset_done().obs_norm
        else:
            g.obs_now = out.obs_norm
    return finished


def _advantages(group: _Group, finished: list[int], hook: RewardHook) -> ppo.Batch:
    """The rollout as PPO's batch, all runs and agents at once (tensors (K*A, T*N, ...)): the
    hook's training rewards, the critics' values and GAE advantages and returns."""
    g, buf, k_runs, a_n = group, group.buffers, len(group.runs), group.env.num_agents
    steps, n, settings = buf.steps, g.num_envs, g.settings
    flat = g.stacked(buf.obs)
    inputs = g.stacked(g.inputs(buf.obs)) if g.centralised else flat
    with torch.no_grad():
        values = g.model.value(inputs).cpu().numpy()  # (K*A, T*N)
        next_values = _next_values(g, values)
    values = values.reshape(k_runs, a_n, steps, n)
    next_values = next_values.reshape(k_runs, a_n, steps, n)
    acts = g.stacked(buf.actions)
    env_rewards = g.stacked(buf.rewards.astype(np.float32))
    rewards = hook.rewards(Rollout(flat, acts, env_rewards, buf.ended.copy(), finished,
                                   [r.training for r in g.runs], steps, n))
    rewards = rewards.reshape(k_runs, a_n, steps, n).cpu().numpy()
    per_t = (2, 0, 1, 3)  # (K, A, T, N) -> (T, K, A, N)
    ends = (buf.terminated.reshape(steps, k_runs, 1, n), buf.ended.reshape(steps, k_runs, 1, n))
    adv = ppo.gae(rewards.transpose(per_t), values.transpose(per_t),
                  next_values.transpose(per_t), *ends, settings.gamma,
                  settings.gae_lambda).transpose(1, 2, 0, 3)  # (K, A, T, N)
    return ppo.Batch(
        obs=inputs,
        actions=acts,
        logp=g.stacked(buf.logp),
        advantages=torch.as_tensor(adv.reshape(k_runs * a_n, -1), dtype=torch.float32,
                                   device=g.device),
        returns=torch.as_tensor((adv + values).reshape(k_runs * a_n, -1), dtype=torch.float32,
                                device=g.device),
    )


def _next_values(group: _Group, values: np.ndarray) -> np.ndarray:
    """V of the observation after each step, (K*A, T*N) like ``values``: the value of step t + 1
    where the episode went on (the same observation); the critics run only on the final
    observations of episodes that ended and on those after the rollout's last step, run by run
    (so a run's numbers do not depend on which other runs share the group)."""
    g, buf = group, group.buffers
    steps, n, a_n = buf.steps, g.num_envs, g.env.num_agents
    nxt = np.empty_like(values)
    nxt[:, :-n] = values[:, n:]
    ended = buf.ended.reshape(steps, len(g.runs), n)
    for j in range(len(g.runs)):
        fresh = ended[:, j] > 0  # (T, N)
        fresh[-1] = True
        at = np.flatnonzero(fresh)  # positions t * N + i
        t, i = np.divmod(at, n)
        obs = torch.as_tensor(g.inputs(buf.next_obs[t, j * n + i])).transpose(0, 1)  # (A, P, .)
        rows = slice(j * a_n, (j + 1) * a_n)
        nxt[rows, at] = g.model.value(obs.contiguous().to(g.device), rows).cpu().numpy()
    return nxt


def _update(group: _Group, batch: ppo.Batch, finished: list[int]) -> None:
    """PPO's minibatch steps for every training run (``updates_per_episode`` x its finished
    episodes, at least 1; the learning rate annealed by episodes done); their diagnostics
    go on each run's table."""
    settings, runs = group.settings, group.runs
    for j, r in enumerate(runs):
        if settings.anneal_lr:
            group.optimizer.lr[j] = settings.learning_rate * max(
                0.0, 1.0 - len(r.curve) / group.budget)
    counts = [settings.updates_per_episode * max(1, f) if r.training else 0
              for f, r in zip(finished, runs, strict=True)]
    stats = ppo.update(group.model, group.optimizer, batch, settings, counts,
                       [r.generator for r in runs]).numpy()
    agents = group.env.agents
    for j, r in enumerate(runs):
        if r.training:
            for a, agent in enumerate(agents):
                r.diagnostics.append([r.spec.run, r.spec.seed, len(r.curve), counts[j], agent,
                                      *stats[j * len(agents) + a].tolist()])


def _checkpoint_due(r: _Run, budget: int) -> bool:
    """A snapshot at the first update after each ``checkpoint_every`` boundary (none at the end:
    ``_finish`` adds the final policy)."""
    due = min(len(r.curve), budget) // r.spec.checkpoint_every
    return due > len(r.snapshots) and len(r.curve) < budget


def _checkpoint(group: _Group, j: int, hook: RewardHook, wall: float) -> None:
    """Run j's snapshot of its policy, and its whole state in ``resume.pt``."""
    r, rows = group.runs[j], group.rows(j)
    model_j = run_state(group.model.state_dict(), len(group.runs), j)
    r.snapshots.append({"episode": len(r.curve), "env_steps": r.env_steps,
                        "model": {k: v.cpu() for k, v in group.exported(model_j).items()}})
    ckpt.save(r.paths["resume"], {
        "run": r.spec.run, "seed": r.spec.seed, "model": model_j,
        "optimizer": group.optimizer.run_state(j), "generator": r.generator.get_state(),
        "env": ckpt.to_storable(group.env.get_state(rows=rows)),
        "obs_now": torch.from_numpy(group.obs_now[rows].copy()),
        "running": torch.from_numpy(group.running[rows].copy()),
        "curve": torch.tensor(r.curve, dtype=torch.float64),
        "diagnostics": r.diagnostics, "snapshots": r.snapshots,
        "env_steps": r.env_steps, "elapsed": wall + r.elapsed_before,
        "hook": hook.run_state(j),
    })


def _report(progress: _Progress, group: _Group, wall: float) -> None:
    """The progress line: episodes done over all runs and the last 100 returns of each."""
    runs, budget, a_n = group.runs, group.budget, group.env.num_agents
    # a curve row: episode, env_steps, wall_s, one return per agent, length, success
    recent = np.array([row[3:3 + a_n] + [row[4 + a_n]] for r in runs for row in r.curve[-100:]],
                      dtype=float)
    progress(sum(min(len(r.curve), budget) for r in runs), wall, recent,
             force=not any(r.training for r in runs))


def _finish(group: _Group, j: int, wall: float) -> pd.DataFrame:
    """Write run j's curve, diagnostics, snapshots and final policy (it has completed)."""
    config, r = group.config, group.runs[j]
    final_state = run_state(group.model.state_dict(), len(group.runs), j)
    curve = r.curve[: r.spec.episodes]
    frame = pd.DataFrame(curve, columns=curve_columns(config.agents)[2:])
    frame.insert(0, "seed", r.spec.seed)
    frame.insert(0, "run", r.spec.run)
    for column, kind in (("episode", int), ("env_steps", int), ("length", int),
                         ("success", bool)):
        frame[column] = frame[column].astype(kind)
    meta = {"run": r.spec.run, "seed": r.spec.seed, "task": r.spec.task, "ppo": r.spec.ppo.name,
            "episodes": len(frame), "env_steps": r.env_steps, "wall_s": wall,
            "package_version": __version__, "config_sha256": config.sha256(),
            "policy": policy_meta(config)}
    trained = {k: v.cpu() for k, v in final_state.items()}
    final_state = group.exported(trained)
    if group.centralised:  # the trained critics, which the executable policy lacks
        meta["critic"] = "centralised: the trained model under key 'centralised'"
    snapshots = r.snapshots + [{"episode": len(frame), "env_steps": r.env_steps,
                                "model": final_state}]
    ckpt.save(r.paths["snapshots"], {"meta": meta, "snapshots": snapshots})
    ckpt.save(r.paths["final"], {"meta": meta, "model": final_state,
                                 **({"centralised": trained} if group.centralised else {})})
    write_csv(pd.DataFrame(r.diagnostics, columns=DIAGNOSTIC_COLUMNS), r.paths["diagnostics"])
    write_csv(frame, r.paths["curve"])
    return frame


def train(config: Config, spec: RunSpec, out_dir: str | Path, threads: int = 1,
          hook: RewardHook | None = None,
          on_checkpoint: Callable[[RunSpec], None] | None = None) -> pd.DataFrame:
    """One run on its own: a group of one."""
    return train_group(config, [spec], [out_dir], threads, hook, on_checkpoint)[0]
