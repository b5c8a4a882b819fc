"""One evaluator for final policies in other worlds: columns of followers, generated layouts,
perturbed worlds and the studies built on them.

A ``World`` is what one batch of episodes is played in: a config (a column length, a
perturbation), a task, obstacles (a generated layout), its episodes and rollout seed, and the
columns that name it in the rows. ``evaluate`` plays every policy (method x seed) in every world,
all policies in one batch per world through one stacked network (``rollout_runs``), and returns
one row per policy and world (or several: one per follower position) with the caller's
summary of its episodes in that world; ``ci_table`` is the one table of means over seeds with
their CIs over the study's units (``auvpaper.eval.stats``, grouped by expert replicate as
``run_replicates`` says).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from auvpaper.config import Config, Ring
from auvpaper.eval.stats import estimate
from auvpaper.pipeline.study import run_replicates

if TYPE_CHECKING:  # the rollout code (numba) loads where episodes are played, so that
    # the table jobs of these evaluations start without it (CHANGELOG.md)
    from auvpaper.rl.actors import Actors
    from auvpaper.rl.rollout import Episode

ALL_TASKS = "all"  # the task label of a row that is the mean over the evaluation tasks

Run = tuple[str, int]  # (method, seed)
# a run's episodes in one world, and the world -> its rows: (labels of the row, e.g. a
# position; metrics)
Summary = Callable[[list["Episode"], "World"], list[tuple[dict, dict]]]


@dataclass(frozen=True)
class World:
    """One batch of episodes: ``config``'s world and ``task``, ``episodes`` episodes from rollout
    seed ``seed``, optional ``obstacles`` (a generated layout); ``labels`` are the row's columns
    that name the world; with ``example``, episode 0 of each method's first seed is kept, labelled
    with it; ``ring`` (its slot 0 at ``rotation`` from +x) is the ring whose routes a summary
    classifies (``eval.routes``), if the world has one."""

    config: Config
    episodes: int
    seed: int
    task: str = "original"
    obstacles: np.ndarray | None = None
    labels: Mapping[str, object] = field(default_factory=dict)
    example: Mapping[str, object] | None = None
    ring: Ring | None = None
    rotation: float = 0.0


def stacked_model(config: Config, policies: Mapping[Run, Actors],
                  transform: Callable[[Actors], Actors] | None = None,
                  what: str = "the final policies") -> Actors:
    """The policies of ``sorted(policies)`` as one stacked network for ``config``'s formation,
    each first passed through ``transform`` (e.g. copied into a column)."""
    from auvpaper.rl.policy import actors_from_state
    from auvpaper.rl.stacking import stack_runs

    runs = sorted(policies)
    states = [(transform(policies[r]) if transform else policies[r]).state_dict() for r in runs]
    return actors_from_state(config, stack_runs(states), what, runs=len(runs))


def mean_summary(metrics: Callable[[Episode, World], dict]) -> Summary:
    """The summary that is one row: the mean over the episodes of ``metrics(episode, world)``."""
    return lambda eps, w: [({}, pd.DataFrame([metrics(e, w) for e in eps]).mean().to_dict())]


def evaluate(policies: Mapping[Run, Actors], worlds: Sequence[World], summary: Summary,
             greedy: bool, model_for: Callable[[Config], Actors] | None = None
             ) -> tuple[pd.DataFrame, list[tuple[dict, Episode]]]:
    """Every policy in every world: the rows (method, seed, the world's labels, the summary's
    labels, episodes, greedy, the summary's metrics) and the kept examples (label, episode).

    ``model_for(config)`` gives the stacked network for a world's config (default:
    ``stacked_model``; built once per config)."""
    from auvpaper.rl.rollout import rollout_runs

    runs = sorted(policies)
    first = {m: min(s for mm, s in runs if mm == m) for m, _ in runs}
    models: dict[int, Actors] = {}
    rows, shown = [], []
    for w in worlds:
        key = id(w.config)
        if key not in models:
            models[key] = (model_for or (lambda c: stacked_model(c, policies)))(w.config)
        per_run = rollout_runs(w.config, models[key], len(runs), w.episodes, w.seed, greedy,
                               task=w.task, record=True, obstacles=w.obstacles,
                               run_seeds=[s for _, s in runs])
        for (method, seed), eps in zip(runs, per_run, strict=True):
            for labels, metrics in summary(eps, w):
                rows.append({"method": method, "seed": seed, **w.labels, **labels,
                             "episodes": len(eps), "greedy": greedy, **metrics})
            if w.example is not None and seed == first[method]:
                shown.append(({"method": method, "seed": seed, **w.example}, eps[0]))
    return pd.DataFrame(rows), shown


def with_all_tasks(rows: pd.DataFrame, keys: list[str], metrics: Sequence[str]) -> pd.DataFrame:
    """The rows and, per ``keys``, their mean over the tasks as task ``ALL_TASKS`` (with the
    episodes behind it summed: a mean of rates over the tasks is a rate over all of them)."""
    groups = rows.groupby(keys, as_index=False)
    every = groups[list(metrics)].mean()
    if "episodes" in rows:
        every["episodes"] = groups["episodes"].sum()["episodes"].to_numpy()
    return pd.concat([rows, every.assign(task=ALL_TASKS)], ignore_index=True)


def is_rate(metric: str) -> bool:
    """Whether a metric is a share of episodes (success, collision, failure rates): its
    interval carries the episodes' binomial noise (``auvpaper.eval.stats``)."""
    return metric.endswith("_rate")


def ci_table(config: Config, rows: pd.DataFrame, keys: list[str], metrics: Sequence[str],
             describe: Callable[[dict, pd.DataFrame], dict] | None = None,
             sort: bool = False) -> pd.DataFrame:
    """Per ``keys`` (``method`` among them): each metric's mean over the seeds of ``rows`` with
    its CI (config ``claims.bootstrap``; two levels for a method that learns from an
    expert; a rate over the rows' ``episodes`` with their binomial noise). ``describe(key,
    group)`` gives the columns between the keys and the metrics (default: the number of
    seeds)."""
    settings, out = config.claims.bootstrap, []
    for key, g in rows.groupby(keys, sort=sort):
        named = dict(zip(keys, key, strict=True))
        row = named | (describe(named, g) if describe else {"seeds": len(g)})
        for metric in metrics:
            episodes = g["episodes"] if is_rate(metric) and "episodes" in g else None
            e = estimate(g[metric], settings, "mean",
                         run_replicates(config, named["method"], g.seed), episodes)
            row |= {metric: e.mean, f"{metric}_low": e.low, f"{metric}_high": e.high}
        out.append(row)
    return pd.DataFrame(out)


def sort_by_task(table: pd.DataFrame, keys: list[str], tasks: Sequence[str]) -> pd.DataFrame:
    """``table`` sorted by ``keys``, the tasks in evaluation order and ``ALL_TASKS`` last."""
    order = {t: i for i, t in enumerate([*tasks, ALL_TASKS])}
    return table.sort_values(keys, key=lambda c: c.map(order) if c.name == "task" else c,
                             ignore_index=True)
