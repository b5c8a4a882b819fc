"""Evaluation of final policies on the three tasks (SPEC §8): traces and metrics.

Every policy is rolled out on the same episodes (``evaluation.seed``; episode j has the same
current in every task and for every method) with actions sampled or greedy as configured; the
choice is written into every output. Traces are HDF5 files in the demonstration layout
(``auvpaper.data.demos``: per step and agent g, a, d, position, heading, action, reward).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.data.demos import write_demos
from auvpaper.io import write_csv
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.rollout import Episode, rollout

METRIC_COLUMNS = ["method", "seed", "task", "greedy", "episodes", "success_rate",
                  "return_leader", "return_follower", "path_length_leader",
                  "path_length_follower", "min_obstacle_distance_leader",
                  "min_obstacle_distance_follower", "mean_route_distance_leader",
                  "mean_follower_distance_error",
                  "heading_spread_leader", "heading_spread_follower"]


def path_length(position: np.ndarray) -> float:
    """Length (m) of a polyline (T+1, 2)."""
    return float(np.hypot(*np.diff(position, axis=0).T).sum())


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
