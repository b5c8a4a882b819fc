"""Expert selection (SPEC §7): pick optimal and sub-optimal policies among the training snapshots,
and export the chosen pairs' demonstrations (``export``).

Each snapshot is measured per agent, with the other agents running the final expert, by its mean
evaluation return over ``experts.select_episodes`` episodes. For each selection the
``experts.pair_candidates`` best snapshots of each agent (highest return for the optimal one,
closest to the target for the sub-optimal one) are combined every way (one snapshot per agent),
each combination is rolled out jointly, and the one with the smallest miss is chosen: the summed
shortfall below the optimal targets, or the summed distance from the sub-optimal targets, in
units of the target. Combining matters because agents from different snapshots were not trained
together. ``selection.csv`` records the joint returns of both choices.

The targets (``experts.targets.optimal/suboptimal``) are (leader, follower) return pairs: in a
formation of n followers every follower is ranked and scored against the follower target. The
joint rollouts grow as ``pair_candidates`` ** (1 + n).
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Config, agent_role
from auvpaper.io import write_csv
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.actors import Actors
from auvpaper.rl.policy import actors_from_state, check_policy_meta
from auvpaper.rl.rollout import rollout, rollout_runs, summarise
from auvpaper.rl.stacking import combine_agents, stack_runs

log = logging.getLogger(__name__)
SELECTION_COLUMNS = ["selection", "agent", "checkpoint_episode", "mean_return", "std_return",
                     "success_rate", "target", "alone_return", "episodes", "greedy"]


@dataclass(frozen=True)
class Choice:
    selection: str  # "optimal" or "suboptimal"
    episodes: tuple[int, ...]  # the chosen snapshot of each agent, leader first


def agent_targets(config: Config, selection: str) -> tuple[float, ...]:
    """Each agent's target return of a selection: the leader's, or the follower's for every
    follower (``experts.targets`` are (leader, follower) pairs)."""
    leader, follower = getattr(config.experts.targets, selection)
    return tuple(leader if agent_role(a) == "leader" else follower for a in config.agents)


def pair_model(config: Config, snapshots: dict[int, dict], *episodes: int) -> Actors:
    """The policy whose agent k is agent k of snapshot ``episodes[k]`` (e.g. the leader of one
    snapshot with the follower of another)."""
    state = combine_agents([snapshots[e] for e in episodes], list(range(len(episodes))))
    return actors_from_state(config, state, "snapshots " + "/".join(map(str, episodes)))


def load_snapshots(path: str | Path, config: Config | None = None) -> dict[int, dict]:
    """Snapshot state dicts (arrays) by training episode; with ``config``, checked against it."""
    data = ckpt.load_arrays(path, required=("snapshots",))
    if config is not None:
        check_policy_meta(config, data.get("meta", {}), path)
    return {int(s["episode"]): s["model"] for s in data["snapshots"]}


def evaluate_pairs(config: Config, snapshots: dict[int, dict], pairs: list[tuple[int, ...]],
                   seed: int) -> list[dict]:
    """The summary of each combination (one snapshot episode per agent, leader first) rolled out
    jointly for ``experts.select_episodes`` episodes, all in one batch (the same episodes for
    each)."""
    states = [combine_agents([snapshots[e] for e in pair], list(range(len(pair))))
              for pair in pairs]
    model = actors_from_state(config, stack_runs(states), "snapshots", runs=len(pairs))
    e = config.experts
    return [summarise(eps) for eps in
            rollout_runs(config, model, len(pairs), e.select_episodes, seed, e.greedy)]


def rank_candidates(table: pd.DataFrame, selection: str, target: float) -> list[int]:
    """One agent's snapshot episodes, best first: highest return, or nearest the target."""
    if selection == "optimal":
        order = table.sort_values(["mean_return", "checkpoint_episode"], ascending=[False, False])
    else:
        order = table.assign(gap=(table.mean_return - target).abs()).sort_values(
            ["gap", "checkpoint_episode"], ascending=[True, False])
    return [int(x) for x in order.checkpoint_episode]


def miss(returns: np.ndarray, targets, selection: str) -> float:
    """How far a pair's joint returns are from the targets, in units of the target."""
    targets = np.asarray(targets, dtype=float)
    off = targets - np.asarray(returns, dtype=float)
    if selection == "optimal":
        off = np.maximum(off, 0.0)  # beating the optimal target is not a miss
    return float(np.sum(np.abs(off) / np.abs(targets)))


def combinations(ranked: dict[str, list[int]], candidates: int):
    """Every choice of one of the top ``candidates`` snapshots per agent (in ``ranked``'s agent
    order), in rank order."""
    return itertools.product(*(r[:candidates] for r in ranked.values()))


def choose_pair(ranked: dict[str, list[int]], evaluate, targets, selection: str,
                candidates: int) -> tuple[int, ...]:
    """The combination of the top ``candidates`` of each agent (one snapshot per agent, in
    ``ranked``'s order: the leader, then the followers) with the least miss.

    ``evaluate(pair)`` rolls the combination out jointly and returns its mean returns per agent.
    Ties go to the first combination in rank order.
    """
    best, best_pair = np.inf, None
    for pair in combinations(ranked, candidates):
        m = miss(evaluate(pair), targets, selection)
        if m < best:
            best, best_pair = m, pair
    return best_pair


def select(config: Config, snapshots_path: str | Path, selection_csv: str | Path,
           candidates_csv: str | Path) -> dict[str, Choice]:
    """Measure every snapshot, choose the experts, write both tables; return the choices."""
    e = config.experts
    snaps = load_snapshots(snapshots_path, config)
    final = max(snaps)
    seed = e.select_seed
    # every snapshot of each agent beside the other agent's final snapshot, in one batch
    agents = config.agents
    measured = [(episode, k) for episode in sorted(snaps) for k in range(len(agents))]
    pairs = [tuple(episode if i == k else final for i in range(len(agents)))
             for episode, k in measured]
    rows = []
    for (episode, k), s in zip(measured, evaluate_pairs(config, snaps, pairs, seed), strict=True):
        rows.append({"agent": agents[k], "checkpoint_episode": episode,
                     "mean_return": s["mean_return"][k], "std_return": s["std_return"][k],
                     "success_rate": s["success_rate"]})
        log.info("snapshot %d %s: %.1f (success %.2f)", episode, agents[k],
                 s["mean_return"][k], s["success_rate"])
    cand = pd.DataFrame(rows)
    write_csv(cand, candidates_csv)

    def alone(agent, episode):
        m = cand[(cand.agent == agent) & (cand.checkpoint_episode == episode)]
        return float(m.mean_return.iloc[0])

    # the candidate pairs of both selections, rolled out jointly in one batch
    targets = {name: agent_targets(config, name) for name in ("optimal", "suboptimal")}
    ranked = {name: {a: rank_candidates(cand[cand.agent == a], name, targets[name][k])
                     for k, a in enumerate(agents)}
              for name in ("optimal", "suboptimal")}
    joint_pairs = sorted({pair for r in ranked.values()
                          for pair in combinations(r, e.pair_candidates)})
    joint = dict(zip(joint_pairs, evaluate_pairs(config, snaps, joint_pairs, seed), strict=True))

    choices = {}
    for name in ("optimal", "suboptimal"):
        pair = choose_pair(ranked[name],
                           lambda p: np.asarray(joint[p]["mean_return"], dtype=float),
                           targets[name], name, e.pair_candidates)
        choices[name] = Choice(name, pair)
        log.info("%s: %s -> %s", name, ", ".join(f"{a} {ep}" for a, ep in zip(
            agents, pair, strict=True)), np.round(joint[pair]["mean_return"], 1))

    out = []
    for name, choice in choices.items():
        s = joint[choice.episodes]
        for k, (a, ep) in enumerate(zip(agents, choice.episodes, strict=True)):
            out.append({"selection": name, "agent": a, "checkpoint_episode": ep,
                        "mean_return": s["mean_return"][k], "std_return": s["std_return"][k],
                        "success_rate": s["success_rate"], "target": targets[name][k],
                        "alone_return": alone(a, ep), "episodes": s["episodes"],
                        "greedy": e.greedy})
    write_csv(pd.DataFrame(out, columns=SELECTION_COLUMNS), selection_csv)
    return choices


def read_selection(path: str | Path) -> dict[str, Choice]:
    """The choices recorded in ``selection.csv`` (one row per agent, leader first)."""
    table = pd.read_csv(path)
    missing = set(SELECTION_COLUMNS) - set(table.columns)
    if missing:
        raise ValueError(f"{path} lacks columns {sorted(missing)}")
    out = {}
    for name, g in table.groupby("selection"):
        if g.agent.iloc[0] != "leader":
            raise ValueError(f"{path}: the {name} rows start with agent {g.agent.iloc[0]!r}, "
                             "expected the leader first")
        out[name] = Choice(name, tuple(int(x) for x in g.checkpoint_episode))
    return out


def export(config: Config, snapshots_path: str | Path, choice: Choice, path: str | Path) -> dict:
    """Roll out a chosen pair for ``demos.episodes`` episodes and write the HDF5 file."""
    from auvpaper.data.demos import write_demos

    snaps = load_snapshots(snapshots_path, config)
    model = pair_model(config, snaps, *choice.episodes)
    episodes = rollout(config, model, config.demos.episodes, config.demos.seed,
                       config.experts.greedy, record=True)
    summary = summarise(episodes)
    write_demos(path, episodes, config, seed=config.demos.seed, metadata={
        "selection": choice.selection,
        **{f"{a}_checkpoint_episode": ep
           for a, ep in zip(config.agents, choice.episodes, strict=True)},
        "greedy": config.experts.greedy,
        "source": str(snapshots_path),
    })
    return summary
