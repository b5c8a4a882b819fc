"""Roll out a pair of policies on the batched environment for a set of episodes.

A learner utility (expert selection, BC's learning curve) that evaluation also uses; it lives in
``rl`` so that ``rl`` never imports ``eval``.

Episode j of a rollout with seed s has the episode seed ``episode_seed(s, j, 0)``, whatever the
batch size, so every method can be evaluated on the same episodes. Actions are sampled from the
policy or taken greedily (arg-max); which one is an argument and is recorded by callers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from auvpaper.config import Config
from auvpaper.env.batch import FormationBatch
from auvpaper.env.equations import reason_names
from auvpaper.rl.networks import ActorCritic
from auvpaper.sim.current import episode_seed


@dataclass
class Episode:
    """One finished episode; per-step arrays have T rows (per pair), observations T + 1."""

    index: int
    seed: int
    success: bool
    reasons: list[str]
    returns: np.ndarray  # (2,) evaluation-reward return per agent
    length: int
    trace: dict[str, np.ndarray] = field(default_factory=dict)


def episode_seeds(seed: int, episodes: int) -> np.ndarray:
    return np.array([episode_seed(seed, j, 0) for j in range(episodes)], dtype=np.uint64)


def rollout(
    config: Config,
    model: ActorCritic,
    episodes: int,
    seed: int,
    greedy: bool,
    task: str = "original",
    delay_s: float | None = None,
    record: bool = False,
    num_envs: int = 128,
) -> list[Episode]:
    """Run ``episodes`` episodes; return them in episode order (with traces if ``record``).

    A trace holds, per agent k (0 leader, 1 follower): ``obs`` (T+1, 2+q) raw, ``actions``,
    ``rewards``, ``terminations``, ``truncations`` (T,), ``position`` (T+1, 2), ``heading``
    (T+1,), and per step ``tracking_error`` (T+1,), ``clearance`` (T+1, 2).
    """
    n = max(1, min(num_envs, episodes))
    env = FormationBatch(n, task=task, config=config, delay_s=delay_s)
    seeds = episode_seeds(seed, episodes)
    generator = torch.Generator().manual_seed(seed)
    device = next(model.parameters()).device
    row_episode = np.arange(n)
    start_seeds = np.zeros(n, dtype=np.uint64)
    start_seeds[:] = seeds[np.minimum(row_episode, episodes - 1)]
    out = env.reset(episode_seeds=start_seeds)
    active = row_episode < episodes
    next_episode = n
    traces = [_new_trace(out, i) for i in range(n)] if record else None
    returns = np.zeros((n, 2))
    done_eps: list[Episode] = []
    obs = out.obs_norm
    while active.any():
        obs_t = torch.as_tensor(obs, dtype=torch.float32, device=device).transpose(0, 1)
        actions, _ = model.act(obs_t, greedy=greedy, generator=None if greedy else generator)
        a = actions.cpu().numpy()
        out = env.step(a[0], a[1])
        returns += out.reward
        if record:
            for i in np.flatnonzero(active & out.active):
                _extend_trace(traces[i], out, i, a[:, i])
        finished = np.flatnonzero(out.done & active)
        for i in finished:
            done_eps.append(Episode(
                index=int(row_episode[i]), seed=int(out.episode_seed[i]),
                success=bool(out.success[i]), reasons=reason_names(int(out.reason[i])),
                returns=returns[i].copy(), length=int(out.steps[i]),
                trace=_finish_trace(traces[i]) if record else {},
            ))
        if finished.size:
            mask = np.zeros(n, bool)
            new_seeds = np.zeros(n, dtype=np.uint64)
            for i in finished:
                if next_episode < episodes:
                    row_episode[i] = next_episode
                    new_seeds[i] = seeds[next_episode]
                    mask[i] = True
                    next_episode += 1
                else:
                    active[i] = False
            returns[finished] = 0.0
            if mask.any():
                out = env.reset_done(rows=mask, episode_seeds=new_seeds)
                if record:
                    for i in np.flatnonzero(mask):
                        traces[i] = _new_trace(out, i)
        obs = out.obs_norm
    return sorted(done_eps, key=lambda e: e.index)


def _new_trace(out, i) -> dict[str, list]:
    return {
        "obs": [out.obs[i].copy()],
        "position": [out.position[i].copy()],
        "heading": [out.heading[i].copy()],
        "tracking_error": [float(out.tracking_error[i])],
        "clearance": [out.clearance[i].copy()],
        "actions": [], "rewards": [], "terminations": [], "truncations": [],
    }


def _extend_trace(trace, out, i, actions) -> None:
    trace["obs"].append(out.obs[i].copy())
    trace["position"].append(out.position[i].copy())
    trace["heading"].append(out.heading[i].copy())
    trace["tracking_error"].append(float(out.tracking_error[i]))
    trace["clearance"].append(out.clearance[i].copy())
    trace["actions"].append(actions.copy())
    trace["rewards"].append(out.reward[i].copy())
    trace["terminations"].append(bool(out.terminated[i]))
    trace["truncations"].append(bool(out.truncated[i]))


def _finish_trace(trace) -> dict[str, np.ndarray]:
    """Stack a trace; per-agent arrays get the agent as their first axis."""
    return {
        "obs": np.stack(trace["obs"], axis=1),  # (2, T+1, 2+q)
        "position": np.stack(trace["position"], axis=1),  # (2, T+1, 2)
        "heading": np.stack(trace["heading"], axis=1),  # (2, T+1)
        "actions": np.stack(trace["actions"], axis=1).astype(np.int64),  # (2, T)
        "rewards": np.stack(trace["rewards"], axis=1),  # (2, T)
        "terminations": np.array(trace["terminations"], dtype=bool),  # (T,)
        "truncations": np.array(trace["truncations"], dtype=bool),  # (T,)
        "tracking_error": np.array(trace["tracking_error"]),  # (T+1,)
        "clearance": np.stack(trace["clearance"], axis=0),  # (T+1, 2)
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
