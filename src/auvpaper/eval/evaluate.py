"""Evaluation of final policies on the three tasks (SPEC §8): traces and metrics.

Every policy is rolled out on the same episodes (``evaluation.seed``; episode j has the same
current in every task and for every method) with actions sampled or greedy as configured; the
choice is written into every output. Traces are HDF5 files in the demonstration layout
(``auvpaper.data.demos``: per step and agent g, a, d, position, heading, action, reward).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from auvpaper.config import AGENTS, Config
from auvpaper.data.demos import write_demos
from auvpaper.io import write_csv
from auvpaper.pipeline.study import run_expert, run_seed

if TYPE_CHECKING:  # the rollout code (numba) loads only where episodes are played
    from auvpaper.rl.actors import Actors
    from auvpaper.rl.rollout import Episode

PER_AGENT = ("return_{agent}", "path_length_{agent}", "min_obstacle_distance_{agent}")
PER_FOLLOWER = ("mean_{agent}_distance_error",)
SPREAD = "heading_spread_{agent}"


def metric_columns(agents: tuple[str, ...]) -> list[str]:
    """The metrics table's columns for the formation's ``agents`` (``config.agents``): with one
    follower the paper's set (``METRIC_COLUMNS``), else one column per agent or follower."""
    followers = agents[1:]
    return ["method", "seed", "task", "greedy", "episodes", "success_rate",
            *[c.format(agent=a) for c in PER_AGENT for a in agents],
            "mean_route_distance_leader",
            *[c.format(agent=a) for c in PER_FOLLOWER for a in followers],
            *[SPREAD.format(agent=a) for a in agents]]


METRIC_COLUMNS = metric_columns(AGENTS)


def path_length(position: np.ndarray) -> float:
    """Length (m) of a polyline (T+1, 2)."""
    return float(np.hypot(*np.diff(position, axis=0).T).sum())


def mean_tracking_error(e: Episode, follower: int = 1) -> float:
    """Mean of follower ``follower``'s tracking error e_t (Eq. 22, to its predecessor) over the
    states after each step."""
    return float(e.trace["tracking_error"][follower - 1, 1:].mean())


def route_distance(e: Episode) -> float:
    """The leader's mean distance g_L to the route over the states after each step (m)."""
    return float(e.trace["obs"][0, 1:, 0].mean())


def distance_error(e: Episode, follower: int, distance_target: float) -> float:
    """Follower ``follower``'s mean |g_F - target| to its predecessor after each step (m)."""
    return float(np.abs(e.trace["obs"][follower, 1:, 0] - distance_target).mean())


def episode_metrics(e: Episode, distance_target: float, agents: tuple[str, ...],
                    sectors: int | None = None) -> dict[str, float]:
    """Metrics of one traced episode of the formation's ``agents``: path lengths, closest
    sensed obstacle, mean g_L, each follower's mean |g_F - 15| (to its predecessor) and the
    spread (standard deviation) of each agent's heading deviation a."""
    t = e.trace
    obs = t["obs"]  # (A, T+1, 2+q)
    # sensed obstacle distance after each step: the paper's q sectors (not the 3-D task's e_z and
    # vertical rays after them; ``sectors``: q, None for all the columns after g and a)
    d = obs[:, 1:, 2:None if sectors is None else 2 + sectors].min(axis=2)
    out = {"success": float(e.success)}
    for k, agent in enumerate(agents):
        out[f"return_{agent}"] = float(e.returns[k])
    for k, agent in enumerate(agents):
        out[f"path_length_{agent}"] = path_length(t["position"][k])
    for k, agent in enumerate(agents):
        out[f"min_obstacle_distance_{agent}"] = float(d[k].min()) if d.shape[1] else np.nan
    out["mean_route_distance_leader"] = route_distance(e)
    for k, agent in enumerate(agents[1:], start=1):
        out[f"mean_{agent}_distance_error"] = distance_error(e, k, distance_target)
    for k, agent in enumerate(agents):
        out[f"heading_spread_{agent}"] = float(obs[k, 1:, 1].std())
    return out


def summarise_task(episodes: list[Episode], config: Config, method: str, seed: int | None,
                   task: str) -> dict:
    """One metrics row: means over the episodes (success rate = share of successes)."""
    rows = pd.DataFrame([episode_metrics(e, config.rewards.follower.distance_target,
                                         config.agents, config.sensors.sectors)
                         for e in episodes])
    means = rows.mean()
    return {
        "method": method, "seed": seed, "task": task, "greedy": config.evaluation.greedy,
        "episodes": len(episodes), "success_rate": means["success"],
        **{k: means[k] for k in metric_columns(config.agents)[6:]},
    }


def evaluate(config: Config, model: Actors, method: str, seed: int | None,
             traces: dict[str, str | Path], metrics_csv: str | Path,
             metadata: dict | None = None) -> pd.DataFrame:
    """Roll out ``model`` on every task of ``traces`` (task -> HDF5 path); write the traces and
    one metrics row per task."""
    from auvpaper.rl.rollout import rollout

    ev = config.evaluation
    rows = []
    for task, path in traces.items():
        episodes = rollout(config, model, ev.episodes, ev.seed, ev.greedy, task=task,
                           record=True, run_seeds=[0 if seed is None else seed])
        write_demos(path, episodes, config, seed=ev.seed, metadata={
            "kind": "evaluation", "method": method, "run_seed": -1 if seed is None else seed,
            "task": task, "greedy": ev.greedy, **(metadata or {})},
            float_dtype=ev.trace_dtype)
        rows.append(summarise_task(episodes, config, method, seed, task))
    frame = pd.DataFrame(rows, columns=metric_columns(config.agents))
    write_csv(frame, metrics_csv)
    return frame


@dataclass(frozen=True)
class RunOutputs:
    """One run's evaluation job: its seed, final policy and output files."""

    seed: int
    final: Path  # final.pt in its run folder (auvpaper.pipeline.study.run_dir)
    metrics: Path  # metrics.csv in its evaluation folder (auvpaper.pipeline.study.eval_dir)
    traces: dict[str, Path]  # task -> {task}.h5 beside metrics.csv


def group_runs(finals: list, metrics: list, traces: list, tasks: list[str]) -> list[RunOutputs]:
    """The runs of a seed group (rules evaluate_{method}_seeds*), in the order of ``metrics``.

    Every path carries its run's seed in its folder (``.../seed{s}/``), which is how a rule
    passes seeds (no param, so regrouping seeds is no rerun trigger). ``finals`` may hold more
    runs than the group (a rule lists every seed of the method); each output seed needs its
    final.pt and a trace ``{task}.h5`` per task, else a ValueError names what is missing."""
    final_of = {run_seed(Path(f).parent): Path(f) for f in finals}
    traces_of: dict[int, dict[str, Path]] = {}
    for t in map(Path, traces):
        traces_of.setdefault(run_seed(t.parent), {})[t.stem] = t
    runs = []
    for m in map(Path, metrics):
        seed = run_seed(m.parent)
        if seed not in final_of:
            raise ValueError(f"{m}: no final.pt of seed {seed} among the inputs {list(finals)}")
        have = traces_of.pop(seed, {})
        if set(have) != set(tasks) or any(p.parent != m.parent for p in have.values()):
            raise ValueError(f"{m}: traces {sorted(map(str, have.values()))} are not one "
                             f"{{task}}.h5 beside it per task of {list(tasks)}")
        runs.append(RunOutputs(seed, final_of[seed], m, {task: have[task] for task in tasks}))
    if traces_of:
        raise ValueError(f"traces of seeds {sorted(traces_of)} without a metrics.csv output")
    return runs


def write_evaluation_summary(config: Config, metrics: list, path: str | Path) -> pd.DataFrame:
    """Every evaluation's metrics.csv in one table (results/eval/summary.csv), with ``expert``:
    the replicate a run learnt from (``auvpaper.pipeline.study.run_expert``; empty for IPPO); the
    experts' own rows have method ``expert`` and seed = their replicate."""
    frame = pd.concat([pd.read_csv(f) for f in metrics], ignore_index=True)
    replicates = [int(r.seed) if r.method == "expert" else run_expert(config, r.method, int(r.seed))
                  for r in frame.itertuples()]
    frame["expert"] = pd.array(replicates, dtype="Int64")
    write_csv(frame, path)
    return frame
