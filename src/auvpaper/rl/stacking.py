"""Stacked state dicts: the networks of several runs (and of several agents each) along one
leading axis, and the cuts and recombinations of them that training, expert selection and the
columns take. Written over indexing and reshapes only, so a function takes a dict of NumPy
arrays (the jobs that only play episodes, without torch) or of tensors alike."""

from __future__ import annotations

import numpy as np


def run_slices(leading: int, runs: int, run: int, agents: int) -> list[slice]:
    """The contiguous row ranges of run ``run`` in a stacked tensor of ``runs`` runs of
    ``agents`` agents: the leading axis is laid out (block, run, agent) with
    ``leading // (runs * agents)`` blocks (actors, critics, ...)."""
    blocks = leading // (runs * agents)
    return [slice(b * runs * agents + run * agents, b * runs * agents + (run + 1) * agents)
            for b in range(blocks)]


def run_rows(leading: int, runs: int, run: int, agents: int) -> np.ndarray:
    """The rows of ``run_slices`` as one index array (it indexes tensors as well)."""
    return np.concatenate([np.arange(s.start, s.stop)
                           for s in run_slices(leading, runs, run, agents)])


def _copy(value):
    """A copy of an array or a tensor."""
    return value.copy() if isinstance(value, np.ndarray) else value.clone()


def _empty(like, shape: tuple[int, ...]):
    """An uninitialised array or tensor of ``like``'s kind and dtype."""
    if isinstance(like, np.ndarray):
        return np.empty(shape, dtype=like.dtype)
    return like.new_empty(shape)


def state_agents(state: dict, runs: int = 1) -> int:
    """The agents per run of an ActorCritic state dict of ``runs`` stacked runs (its logit mask
    has a row per run and agent); other networks' callers pass ``agents`` themselves."""
    if "logit_mask" not in state:
        raise ValueError("a state dict without a logit mask: pass the number of agents")
    return state["logit_mask"].shape[0] // runs


def run_state(state: dict, runs: int, run: int, agents: int | None = None) -> dict:
    """One run's state dict (the single-run layout) cut from a stacked group's of ``agents``
    agents per run (default: an ActorCritic's own count); a copy."""
    agents = state_agents(state, runs) if agents is None else agents
    return {k: _copy(v[run_rows(v.shape[0], runs, run, agents)]) for k, v in state.items()}


def stack_runs(states: list[dict], agents: int | None = None) -> dict:
    """A group's state dict from single-run state dicts (inverse of ``run_state``)."""
    runs = len(states)
    agents = state_agents(states[0]) if agents is None else agents
    out = {}
    for key, ref in states[0].items():
        value = _empty(ref, (ref.shape[0] * runs, *ref.shape[1:]))
        for j, s in enumerate(states):
            value[run_rows(value.shape[0], runs, j, agents)] = s[key]
        out[key] = value
    return out


def map_agents(state: dict, source_agents: int, agent_of: list[int]) -> dict:
    """A state dict of ``len(agent_of)`` agents whose agent k is agent ``agent_of[k]`` of
    ``state`` (a single run of ``source_agents`` agents): e.g. a one-follower policy's follower
    copied to every position of a column. Parameters are stacked as (actors..., critics...)."""
    out = {}
    for key, ref in state.items():
        per_agent = ref.shape[0] // source_agents  # 2 for network parameters, 1 for the mask
        blocks = ref.reshape(per_agent, source_agents, *ref.shape[1:])
        out[key] = _copy(blocks[:, list(agent_of)].reshape(per_agent * len(agent_of),
                                                           *ref.shape[1:]))
    return out


def combine_agents(states: list[dict], agent_of: list[int]) -> dict:
    """A state dict whose agent k comes from ``states[agent_of[k]]`` (e.g. a leader snapshot with
    the final follower). Parameters are stacked as (actors..., critics...)."""
    n = len(agent_of)
    out = {}
    for key, ref in states[0].items():
        out[key] = _copy(ref)
        per_agent = ref.shape[0] // n  # 2 for network parameters, 1 for the logit mask
        for k, src in enumerate(agent_of):
            for j in range(per_agent):
                out[key][j * n + k] = states[src][key][j * n + k]
    return out
