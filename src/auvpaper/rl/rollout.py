"""Roll out the formation's policies (one per agent) on the batched environment for a set of
episodes.

A learner utility (expert selection, BC's learning curve) that evaluation also uses; it lives in
``rl`` so that ``rl`` never imports ``eval``.

Episode j of a rollout with seed s has the episode seed ``episode_seed(s, j, 0)``, whatever the
batch size, so every method can be evaluated on the same episodes. Actions are sampled from the
policy or taken greedily (arg-max); which one is an argument and is recorded by callers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from auvpaper.config import Config
from auvpaper.env.batch import FormationBatch
from auvpaper.env.equations import reason_names
from auvpaper.rl.actors import Actors
from auvpaper.sim.current import episode_seed

if TYPE_CHECKING:
    from auvpaper.rl.networks import ActorCritic

ACTIONS = 1 << 40  # episode_seed(seed, run seed, ACTIONS) seeds a run's action draws


@dataclass
class Episode:
    """One finished episode; per-step arrays have T rows (per step), observations T + 1."""

    index: int
    seed: int
    success: bool
    reasons: list[str]
    returns: np.ndarray  # (A,) evaluation-reward return per agent
    length: int
    trace: dict[str, np.ndarray] = field(default_factory=dict)


def episode_seeds(seed: int, episodes: int) -> np.ndarray:
    return np.array([episode_seed(seed, j, 0) for j in range(episodes)], dtype=np.uint64)


def rollout(config: Config, model: Actors | ActorCritic, episodes: int, seed: int,
            greedy: bool, **options) -> list[Episode]:
    """Run ``episodes`` episodes; return them in episode order (with traces if ``record``).
    ``options``: those of ``rollout_runs`` (task, delay_s, record, num_envs, obstacles,
    run_seeds).

    A trace holds, per agent k (0 leader, 1 ... n the followers): ``obs`` (A, T+1, 2+q) raw,
    ``actions``, ``rewards`` (A, T), ``position`` (A, T+1, 2), ``heading`` (A, T+1), and
    ``terminations``, ``truncations`` (T,), ``tracking_error`` (n, T+1) per follower,
    ``clearance`` (T+1, A), ``agent_reason`` (A,) the bits each agent met at the end; with
    the six_dof vehicle model also ``attitude`` (A, T+1, 3): depth, roll and pitch
    (``StepOutput.attitude``), in the 3-D task ``sensed`` (A, T+1), the d of the obstacle term.
    """
    return rollout_runs(config, model, 1, episodes, seed, greedy, **options)[0]


def rollout_runs(
    config: Config,
    model: Actors | ActorCritic,
    runs: int,
    episodes: int,
    seed: int,
    greedy: bool,
    task: str | None = None,
    delay_s: float | None = None,
    record: bool = False,
    num_envs: int = 128,
    obstacles: np.ndarray | None = None,
    run_seeds: Sequence[int] | None = None,
) -> list[list[Episode]]:
    """``rollout`` of each of the ``runs`` stacked policies of ``model`` (``stack_runs``), all in
    one batch: run r's rows are ``r * n ... (r + 1) * n``, and every run plays the same
    episodes (the same episode seeds and action draws, ``_Uniforms``) as it would alone.
    ``task`` defaults to the one trained on (config ``training.task``: the experts' selection,
    the demonstrations, BC's curve, the delay sweep); ``obstacles`` (K, 3) replaces ``task``'s
    layout (``FormationBatch``). ``run_seeds[r]``
    (default 0): the training seed of run r, which with ``seed`` seeds its action draws, so
    one seed's runs of different methods are paired and different seeds draw independently.
    ``model``: the Actors of the jobs that play episodes, or a learner's ActorCritic (sampled
    the same way, ``Actors.of``).

    Long because the step loop keeps its per-step buffers local: split, each piece would
    take them all."""
    n = max(1, min(num_envs, episodes))
    rows = runs * n
    env = FormationBatch(rows, task=config.training.task if task is None else task,
                         config=config, delay_s=delay_s, obstacles=obstacles)
    seeds = episode_seeds(seed, episodes)
    draws = _Uniforms(seed, [0] * runs if run_seeds is None else list(run_seeds),
                      env.num_agents, n)
    actors = model if isinstance(model, Actors) else Actors.of(model)
    row_run = np.repeat(np.arange(runs), n)
    row_episode = np.tile(np.arange(n), runs)
    out = env.reset(episode_seeds=seeds[np.minimum(row_episode, episodes - 1)])
    active = row_episode < episodes
    next_episode = np.full(runs, n)
    traces = _Traces(out, config.world.time_limit_steps) if record else None
    a_n = env.num_agents
    returns = np.zeros((rows, a_n))
    done_eps: list[list[Episode]] = [[] for _ in range(runs)]
    obs = out.obs_norm
    while active.any():
        actions = _act(actors, obs, runs, n, greedy, draws)
        per_agent = actions.transpose(1, 0, 2).reshape(a_n, rows)
        out = env.step(*per_agent)
        returns += out.reward
        if record:
            traces.extend(out, np.flatnonzero(active & out.active), per_agent)
        finished = np.flatnonzero(out.done & active)
        for i in finished:
            done_eps[row_run[i]].append(Episode(
                index=int(row_episode[i]), seed=int(out.episode_seed[i]),
                success=bool(out.success[i]), reasons=reason_names(int(out.reason[i])),
                returns=returns[i].copy(), length=int(out.steps[i]),
                trace=traces.finish(i) if record else {},
            ))
        if finished.size:
            mask = np.zeros(rows, bool)
            new_seeds = np.zeros(rows, dtype=np.uint64)
            for i in finished:
                r = row_run[i]
                if next_episode[r] < episodes:
                    row_episode[i] = next_episode[r]
                    new_seeds[i] = seeds[next_episode[r]]
                    mask[i] = True
                    next_episode[r] += 1
                else:
                    active[i] = False
            returns[finished] = 0.0
            if mask.any():
                out = env.reset_done(rows=mask, episode_seeds=new_seeds)
                if record:
                    traces.start(out, np.flatnonzero(mask))
        obs = out.obs_norm
    return [sorted(eps, key=lambda e: e.index) for eps in done_eps]


class _Uniforms:
    """The uniform draws that sample the actions, (runs * A, n) per step: run r's from its own
    generator, seeded with the rollout seed and ``run_seeds[r]``, so a run's actions do not
    depend on the runs beside it. Drawn ``BLOCK`` steps at a time (one call per run and block,
    not per step), by ``TorchRand``: the draws of ``torch.rand`` without torch."""

    BLOCK = 64

    def __init__(self, seed: int, run_seeds: list[int], agents: int, n: int) -> None:
        self.shape = (self.BLOCK, agents, n)
        self.generators = [TorchRand(int(episode_seed(seed, s, ACTIONS))) for s in run_seeds]
        self.block = np.empty(0, dtype=np.float32)
        self.t = self.BLOCK

    def next(self) -> np.ndarray:
        if self.t == self.BLOCK:
            self.block = np.concatenate([g.rand(self.shape) for g in self.generators],
                                        axis=1)  # (BLOCK, runs*A, n)
            self.t = 0
        self.t += 1
        return self.block[self.t - 1]


class TorchRand:
    """``torch.rand(shape, generator=torch.Generator().manual_seed(seed))``, draw for draw, in
    NumPy: torch's CPU generator is MT19937 seeded with the seed's low 32 bits (the reference
    initialisation, which NumPy's legacy seeding also is), and a float32 draw keeps the low 24
    bits of one 32-bit output, times 2^-24. So the jobs that play episodes need not load torch
    for it (``tests/test_rollout_draws.py`` checks it against torch for many seeds and
    shapes)."""

    def __init__(self, seed: int) -> None:
        self.bits = np.random.MT19937(0)
        self.bits._legacy_seeding(int(seed) & 0xFFFFFFFF)

    def rand(self, shape: tuple[int, ...]) -> np.ndarray:
        raw = self.bits.random_raw(int(np.prod(shape)))
        return ((raw & 0xFFFFFF).astype(np.float32) * np.float32(2.0**-24)).reshape(shape)


def _act(actors: Actors, obs: np.ndarray, runs: int, n: int, greedy: bool,
         draws: _Uniforms) -> np.ndarray:
    """Actions (runs, A, n) of the stacked policies for the batch's observations (runs * n, A,
    obs): the actors' agent rows are (run, agent), each with its run's n rows."""
    a_n = obs.shape[1]
    x = obs.astype(np.float32, copy=False)
    x = x.reshape(runs, n, a_n, -1).transpose(0, 2, 1, 3).reshape(a_n * runs, n, -1)
    actions = actors.act(np.ascontiguousarray(x), greedy, draws.next())
    return actions.reshape(runs, a_n, n)


class _Traces:
    """The traces of a rollout's rows, filled for every recording row at once each step (a
    Python loop over the rows and fields was most of an evaluation's time). Row i holds its
    current episode's states (T+1) and steps (T); ``finish`` cuts them out."""

    STATES = ("obs", "position", "heading", "tracking_error", "clearance", "agent_reason")

    def __init__(self, out, capacity: int):
        n = out.obs.shape[0]
        self.steps = np.zeros(n, dtype=np.int64)
        self.fields = self.STATES + tuple(k for k in ("attitude", "sensed")
                                          if getattr(out, k) is not None)
        self.states = {k: self._buffer(getattr(out, k), capacity + 1) for k in self.fields}
        self.actions = np.empty((n, capacity, out.reward.shape[1]), dtype=np.int64)
        self.rewards = self._buffer(out.reward, capacity)
        self.terminations = np.empty((n, capacity), dtype=bool)
        self.truncations = np.empty((n, capacity), dtype=bool)
        self.start(out, np.arange(n))

    @staticmethod
    def _buffer(like: np.ndarray, length: int) -> np.ndarray:
        return np.empty((like.shape[0], length, *like.shape[1:]), dtype=like.dtype)

    def _grow(self) -> None:
        """Double the capacity (an episode longer than the buffers were sized for)."""
        def double(v: np.ndarray) -> np.ndarray:
            return np.concatenate([v, np.empty_like(v)], axis=1)

        self.states = {k: double(v) for k, v in self.states.items()}
        self.actions, self.rewards, self.terminations, self.truncations = map(
            double, (self.actions, self.rewards, self.terminations, self.truncations))

    def start(self, out, rows: np.ndarray) -> None:
        """New episodes in ``rows``: their first states."""
        self.steps[rows] = 0
        for k in self.fields:
            self.states[k][rows, 0] = getattr(out, k)[rows]

    def extend(self, out, rows: np.ndarray, actions: np.ndarray) -> None:
        """One step of ``rows``: the actions (agents, rows) taken and what followed."""
        t = self.steps[rows]
        while t.size and t.max() >= self.rewards.shape[1]:
            self._grow()
        for k in self.fields:
            self.states[k][rows, t + 1] = getattr(out, k)[rows]
        self.actions[rows, t] = actions[:, rows].T
        self.rewards[rows, t] = out.reward[rows]
        self.terminations[rows, t] = out.terminated[rows]
        self.truncations[rows, t] = out.truncated[rows]
        self.steps[rows] += 1

    def finish(self, i: int) -> dict[str, np.ndarray]:
        """Row ``i``'s episode; per-agent arrays get the agent as their first axis."""
        t = int(self.steps[i])
        s = {k: v[i, :t + 1] for k, v in self.states.items()}
        extra = ({"attitude": s["attitude"].transpose(1, 0, 2).copy()}  # (A, T+1, 3)
                 if "attitude" in s else {})
        if "sensed" in s:  # the 3-D task
            extra["sensed"] = s["sensed"].T.copy()  # (A, T+1)
        return extra | {
            "obs": s["obs"].transpose(1, 0, 2).copy(),  # (A, T+1, 2+q)
            "position": s["position"].transpose(1, 0, 2).copy(),  # (A, T+1, 2)
            "heading": s["heading"].T.copy(),  # (A, T+1)
            "actions": self.actions[i, :t].T.copy(),  # (A, T)
            "rewards": self.rewards[i, :t].T.copy(),  # (A, T)
            "terminations": self.terminations[i, :t].copy(),  # (T,)
            "truncations": self.truncations[i, :t].copy(),  # (T,)
            "tracking_error": s["tracking_error"].T.copy(),  # (n, T+1), C order
            "clearance": s["clearance"].copy(),  # (T+1, A)
            "agent_reason": s["agent_reason"][-1].copy(),  # (A,)
        }


def summarise(episodes: list[Episode]) -> dict:
    """Mean and std of the returns per agent, success rate and mean length."""
    r = np.array([e.returns for e in episodes])
    return {
        "episodes": len(episodes),
        "mean_return": r.mean(axis=0),
        "std_return": r.std(axis=0),
        "success_rate": float(np.mean([e.success for e in episodes])),
        "mean_length": float(np.mean([e.length for e in episodes])),
    }
