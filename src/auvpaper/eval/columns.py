"""Zero-shot columns (docs/formations.md, SPEC §12): the final one-follower policies in columns of n
followers, the follower network copied to every position (``rl.policy.column_policy``).

For each column length n of ``columns.followers``, every run (method x seed) plays the same
``columns.episodes`` episodes (``columns.seed``) on every evaluation task, all runs in one batch
per task through one stacked network. Per run, task and follower position: the formation's
success rate (the leader reaches the goal and no vehicle fails), the share of episodes that end
in a collision between vehicles, the share in which this position failed itself, its mean
tracking error e_t (Eq. 22, to its predecessor) and its mean |g_F - 15| (the distance kept).

Tables: per method, column length, position and task (and ``all``, the mean over the tasks),
the mean over seeds with its CI (``claims.bootstrap``); and per method and column
length, the growth of the tracking error down the column: each seed's least-squares slope of
the error against the position, its mean over seeds with the CI.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from auvpaper.config import Config, with_followers
from auvpaper.data.demos import write_examples
from auvpaper.env import equations as eq
from auvpaper.eval.evaluate import distance_error, mean_tracking_error
from auvpaper.eval.stats import difference, estimate
from auvpaper.eval.worlds import (
    ALL_TASKS,
    World,
    ci_table,
    evaluate,
    is_rate,
    sort_by_task,
    stacked_model,
    with_all_tasks,
)
from auvpaper.io import write_csv
from auvpaper.pipeline.study import run_replicates

if TYPE_CHECKING:  # the rollout code (numba) loads only where episodes are played
    from auvpaper.rl.actors import Actors
    from auvpaper.rl.rollout import Episode

METRICS = ("success_rate", "collision_rate", "failure_rate", "mean_tracking_error",
           "mean_distance_error")
EXAMPLE_TASKS = ("continuous", "dense_closure")  # the trajectories figure's tasks (like Fig 12)


def position_metrics(e: Episode, position: int, distance_target: float) -> dict[str, float]:
    """One episode's numbers for follower ``position`` (1 = behind the leader)."""
    own = int(e.trace["agent_reason"][position])
    return {"success_rate": float(e.success),
            "collision_rate": float(any(int(r) & eq.VEHICLE_COLLISION
                                        for r in e.trace["agent_reason"])),
            "failure_rate": float(own & eq.OWN_FAILURES != 0),
            "mean_tracking_error": mean_tracking_error(e, position),
            "mean_distance_error": distance_error(e, position, distance_target)}


def evaluate_column(config: Config, followers: int,
                    policies: Mapping[tuple[str, int], Actors],
                    examples: str | os.PathLike | None = None) -> pd.DataFrame:
    """One row per run (method, seed), task and follower position of a column of
    ``followers``; with ``examples``, episode 0 of each method's first seed on the
    ``EXAMPLE_TASKS`` is written there (HDF5, the demonstration layout, one file)."""
    from auvpaper.rl.policy import column_policy

    c, ev = config.columns, config.evaluation
    world = with_followers(config, followers, "config key columns.followers")
    target = world.rewards.follower.distance_target

    def summary(eps, _world):
        return [({"position": p}, pd.DataFrame([position_metrics(e, p, target) for e in eps])
                 .mean().to_dict()) for p in range(1, followers + 1)]

    worlds = [World(world, c.episodes, c.seed, task, labels={"task": task, "followers": followers},
                    example={"task": task} if task in EXAMPLE_TASKS else None)
              for task in ev.tasks]
    rows, shown = evaluate(policies, worlds, summary, ev.greedy, model_for=lambda w: stacked_model(
        w, policies, lambda p: column_policy(w, p), "the final policies as a column"))
    if examples is not None:
        write_examples(examples, shown, world, world.columns.seed, "column_examples")
    return rows


def column_table(config: Config, rows: pd.DataFrame) -> pd.DataFrame:
    """Per method, column length, position and task: each metric's mean over seeds with its
    CI."""
    keys = ["method", "followers", "position", "task"]
    table = ci_table(config, with_all_tasks(rows, ["method", "seed", "followers", "position"],
                                            METRICS), keys, METRICS)
    return sort_by_task(table, keys, config.evaluation.tasks)


def error_slopes(config: Config, rows: pd.DataFrame) -> pd.DataFrame:
    """Per method and column length (n >= 2), over all tasks: the slope (per position) of the
    mean tracking error down the column, each seed's least-squares fit, the mean over seeds
    with its CI, and whether the CI says it grows (``grows``: low > 0)."""
    t = with_all_tasks(rows, ["method", "seed", "followers", "position"], METRICS)
    t = t[(t.task == ALL_TASKS) & (t.followers >= 2)]
    out = []
    for (method, n), g in t.groupby(["method", "followers"], sort=True):
        by_seed = list(g.groupby("seed"))
        slopes = [np.polyfit(s.position, s.mean_tracking_error, 1)[0] for _, s in by_seed]
        e = estimate(pd.Series(slopes), config.claims.bootstrap, "mean",
                     run_replicates(config, method, [seed for seed, _ in by_seed]))
        out.append({"method": method, "followers": n, "seeds": len(slopes),
                    "slope_per_position": e.mean, "low": e.low, "high": e.high,
                    "grows": bool(e.low > 0)})
    return pd.DataFrame(out)


def write_tables(config: Config, rows: pd.DataFrame, table_path: str | os.PathLike,
                 slopes_path: str | os.PathLike) -> tuple[pd.DataFrame, pd.DataFrame]:
    table, slopes = column_table(config, rows), error_slopes(config, rows)
    write_csv(table, table_path)
    write_csv(slopes, slopes_path)
    return table, slopes


def compare_trained(config: Config, zero_shot: pd.DataFrame, trained: pd.DataFrame,
                    trained_config: Config | None = None) -> pd.DataFrame:
    """Does training in the column beat the copied follower (docs/formations.md)? Per method in both
    and per quantity (the formation's success rate; each position's tracking error), over all
    tasks: the zero-shot and the trained mean over seeds with CIs, and trained - zero-shot with
    its CI (``claims.bootstrap``, the mean; seeds resampled on each side); both row
    sets are ``evaluate_column`` rows of the same column length. ``trained_config``: the
    formation study's config (its expert replicates group the trained runs; default
    ``config``)."""
    lengths = set(zero_shot.followers) | set(trained.followers)
    if len(lengths) != 1:
        raise ValueError(f"the zero-shot and the trained rows have column lengths "
                         f"{sorted(lengths)}; compare one length")
    settings = config.claims.bootstrap
    z, tr = (with_all_tasks(r, ["method", "seed", "followers", "position"], METRICS)
             .query("task == @ALL_TASKS") for r in (zero_shot, trained))
    quantities = [("success_rate", 1)] + [("mean_tracking_error", k)
                                          for k in sorted(set(tr.position))]
    out = []
    for method in [m for m in dict.fromkeys(tr.method) if m in set(z.method)]:
        for metric, position in quantities:
            za = z[(z.method == method) & (z.position == position)]
            tb = tr[(tr.method == method) & (tr.position == position)]
            a, b = za[metric], tb[metric]
            ga = run_replicates(config, method, za.seed)
            gb = run_replicates(trained_config or config, method, tb.seed)
            # a rate carries its episodes' binomial noise (an interval inside 0-100 %)
            rate = is_rate(metric) and "episodes" in za and "episodes" in tb
            na, nb = (za["episodes"], tb["episodes"]) if rate else (None, None)
            ea, eb = estimate(a, settings, "mean", ga, na), estimate(b, settings, "mean", gb, nb)
            d = difference(b, a, settings, "mean", gb, ga, tb.seed, za.seed,  # paired by seed
                           int(min(na.min(), nb.min())) if rate else None)
            out.append({"method": method, "followers": int(next(iter(lengths))),
                        "quantity": metric,
                        "position": "formation" if metric == "success_rate" else position,
                        "zero_shot": ea.mean, "zero_shot_low": ea.low,
                        "zero_shot_high": ea.high, "zero_shot_seeds": ea.n,
                        "trained": eb.mean, "trained_low": eb.low, "trained_high": eb.high,
                        "trained_seeds": eb.n, "difference": d.point, "low": d.low,
                        "high": d.high, "verdict": _better(metric, d)})
    return pd.DataFrame(out)


def _better(metric: str, d) -> str:
    """Which side the CI of trained - zero-shot favours (success: higher; error: lower)."""
    if not (d.low > 0 or d.high < 0):
        return "inconclusive"
    trained_higher = d.low > 0
    return "trained better" if trained_higher == (metric == "success_rate") else (
        "zero-shot better")
