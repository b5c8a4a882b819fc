"""Evaluation of final policies on the three tasks (SPEC §8): traces and metrics.

Every policy is rolled out on the same episodes (``evaluation.seed``; episode j has the same
current in every task and for every method) with actions sampled or greedy as configured; the
choice is written into every output. Traces are HDF5 files in the demonstration layout
(``auvpaper.data.demos``: per step and agent g, a, d, position, heading, action, reward).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.data.demos import write_demos
from auvpaper.io import write_csv
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.rollout import Episode, rollout
from auvpaper.study import run_expert, run_seed

METRIC_COLUMNS = ["method", "seed", "task", "greedy", "episodes", "success_rate",
                  "return_leader", "return_follower", "path_length_leader",
                  "path_length_follower", "min_obstacle_distance_leader",
                  "min_obstacle_distance_follower", "mean_route_distance_leader",
                  "mean_follower_distance_error",
                  "heading_spread_leader", "heading_spread_follower"]


def path_length(position: np.ndarray) -> float:
    """Length (m) of a polyline (T+1, 2)."""
    return float(np.hypot(*np.diff(position, axis=0).T).sum())


def mean_tracking_error(e: Episode, follower: int = 1) -> float:
    """Mean of follower ``follower``'s tracking error e_t (Eq. 22, to its predecessor) over the
    states after each step."""
    return float(e.trace["tracking_error"][follower - 1, 1:].mean())


def episode_metrics(e: Episode, distance_target: float) -> dict[str, float]:
    """Metrics of one traced episode: path lengths, closest sensed obstacle, mean g_L, mean
    |g_F - 15| and the spread (standard deviation) of each agent's heading deviation a."""
    t = e.trace
    obs = t["obs"]  # (2, T+1, 2+q)
    d = obs[:, 1:, 2:].min(axis=2)  # sensed obstacle distance after each step
    return {
        "success": float(e.success),
        "return_leader": float(e.returns[0]),
        "return_follower": float(e.returns[1]),
        "path_length_leader": path_length(t["position"][0]),
        "path_length_follower": path_length(t["position"][1]),
        "min_obstacle_distance_leader": float(d[0].min()) if d.shape[1] else np.nan,
        "min_obstacle_distance_follower": float(d[1].min()) if d.shape[1] else np.nan,
        "mean_route_distance_leader": float(obs[0, 1:, 0].mean()),
        "mean_follower_distance_error": float(np.abs(obs[1, 1:, 0] - distance_target).mean()),
        "heading_spread_leader": float(obs[0, 1:, 1].std()),
        "heading_spread_follower": float(obs[1, 1:, 1].std()),
    }


def summarise_task(episodes: list[Episode], config: Config, method: str, seed: int | None,
                   task: str) -> dict:
    """One metrics row: means over the episodes (success rate = share of successes)."""
    rows = pd.DataFrame([episode_metrics(e, config.rewards.follower.distance_target)
                         for e in episodes])
    means = rows.mean()
    return {
        "method": method, "seed": seed, "task": task, "greedy": config.evaluation.greedy,
        "episodes": len(episodes), "success_rate": means["success"],
        **{k: means[k] for k in METRIC_COLUMNS[6:]},
    }


def evaluate(config: Config, model: ActorCritic, method: str, seed: int | None,
             traces: dict[str, str | Path], metrics_csv: str | Path,
             metadata: dict | None = None) -> pd.DataFrame:
    """Roll out ``model`` on every task of ``traces`` (task -> HDF5 path); write the traces and
    one metrics row per task."""
    ev = config.evaluation
    rows = []
    for task, path in traces.items():
        episodes = rollout(config, model, ev.episodes, ev.seed, ev.greedy, task=task,
                           record=True)
        write_demos(path, episodes, config, seed=ev.seed, metadata={
            "kind": "evaluation", "method": method, "run_seed": -1 if seed is None else seed,
            "task": task, "greedy": ev.greedy, **(metadata or {})})
        rows.append(summarise_task(episodes, config, method, seed, task))
    frame = pd.DataFrame(rows, columns=METRIC_COLUMNS)
    write_csv(frame, metrics_csv)
    return frame


@dataclass(frozen=True)
class RunOutputs:
    """One run's evaluation job: its seed, final policy and output files."""

    seed: int
    final: Path  # final.pt in its run folder (auvpaper.study.run_dir)
    metrics: Path  # metrics.csv in its evaluation folder (auvpaper.study.eval_dir)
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
    the replicate a run learnt from (``auvpaper.study.run_expert``; empty for IPPO); the
    experts' own rows have method ``expert`` and seed = their replicate."""
    frame = pd.concat([pd.read_csv(f) for f in metrics], ignore_index=True)
    replicates = [int(r.seed) if r.method == "expert" else run_expert(config, r.method, int(r.seed))
                  for r in frame.itertuples()]
    frame["expert"] = pd.array(replicates, dtype="Int64")
    write_csv(frame, path)
    return frame
