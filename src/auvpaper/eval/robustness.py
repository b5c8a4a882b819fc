"""Robustness sweeps (SPEC §12, config ``robustness``): every final policy in perturbed worlds.

The worlds are the nominal one and, for each sweep, each of its other values
(``auvpaper.pipeline.sweeps``). In a world every policy (method x seed) runs the same
``robustness.episodes`` episodes (``robustness.seed``) on every evaluation task, all policies in
one batch per task through one stacked network (``rollout_runs``: one environment of policies x
episodes rows, not a rollout per policy with its per-step overheads). Each run and task keeps
numbers, not traces: the success rate, the mean tracking error e_t (Eq. 22) and the leader's
mean route distance g_L, each computed by the evaluation's own metrics
(``auvpaper.eval.evaluate``).

Tables: per sweep, the mean over seeds of each metric per method, task (and ``all``, the mean
over the tasks) and value, with its CI (``auvpaper.eval.stats``, config
``claims.bootstrap``), the nominal value and extrapolation marked; a summary per method, sweep
and metric: the nominal value, the mean and the worst case over the sweep's values.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from auvpaper import config_checks
from auvpaper.config import Config, from_dict
from auvpaper.eval.evaluate import mean_tracking_error, route_distance
from auvpaper.eval.stats import difference, estimate
from auvpaper.eval.worlds import (
    ALL_TASKS,
    World,
    ci_table,
    evaluate,
    mean_summary,
    sort_by_task,
    with_all_tasks,
)
from auvpaper.io import write_csv
from auvpaper.pipeline import sweeps
from auvpaper.pipeline.study import run_replicates
from auvpaper.sim.calibration import calibrate

if TYPE_CHECKING:  # the rollout code (numba) loads only where episodes are played
    from auvpaper.rl.actors import Actors
    from auvpaper.rl.rollout import Episode

NOMINAL = "nominal"  # the world name of the unperturbed world
# each metric and its worst case over a sweep's values
METRICS = {"success_rate": "min", "mean_tracking_error": "max",
           "mean_route_distance_leader": "max"}


def _sweep(config: Config, name: str) -> dict:
    if name not in config.robustness.sweeps:
        raise ValueError(f"unknown sweep {name!r} (config key robustness.sweeps; known: "
                         f"{', '.join(config.robustness.sweeps)})")
    return config.merged["robustness"]["sweeps"][name]


def nominal_value(config: Config, name: str) -> float:
    return config_checks.nominal_value(config.merged, _sweep(config, name))


def world_values(config: Config, name: str) -> list[float]:
    """The values of sweep ``name`` other than the nominal one (the nominal world is shared)."""
    nominal = nominal_value(config, name)
    return [v for v in config.robustness.sweeps[name].values
            if not config_checks.is_nominal(v, nominal)]


def world_config(config: Config, name: str, value: float) -> Config:
    """The config of the world at ``value`` of sweep ``name``."""
    data = sweeps.perturbed(config.merged, _sweep(config, name), value)
    if data is config.merged:
        return config
    return from_dict(data, source=f"{config.source} with robustness.sweeps.{name} at {value!r}",
                     study=False)


def episode_numbers(e: Episode) -> dict[str, float]:
    """One episode's numbers in a perturbed world (the evaluation's own metrics)."""
    return {"success_rate": float(e.success), "mean_tracking_error": mean_tracking_error(e),
            "mean_route_distance_leader": route_distance(e)}


def evaluate_world(world: Config, policies: Mapping[tuple[str, int], Actors],
                   tasks: list[str], episodes: int, seed: int, greedy: bool) -> pd.DataFrame:
    """One row per run (method, seed) and task: the means of the metrics over the episodes.
    Every run plays the same episodes; all of them act through one stacked network."""
    worlds = [World(world, episodes, seed, task, labels={"task": task}) for task in tasks]
    return evaluate(policies, worlds, mean_summary(lambda e, _: episode_numbers(e)), greedy)[0]


def run_world(config: Config, name: str, policies: Mapping[tuple[str, int], Actors],
              path: str | os.PathLike) -> pd.DataFrame:
    """Evaluate world ``name`` (``NOMINAL`` or a sweep: each of its non-nominal values) on the
    evaluation tasks; write one row per value, run and task to ``path`` and return them."""
    r, ev = config.robustness, config.evaluation
    values = [None] if name == NOMINAL else world_values(config, name)
    frames = []
    for value in values:
        world = config if value is None else world_config(config, name, value)
        rows = evaluate_world(world, policies, list(ev.tasks), r.episodes, r.seed, ev.greedy)
        rows.insert(0, "value", [value] * len(rows))
        rows.insert(0, "world", name)
        frames.append(rows)
    frame = pd.concat(frames, ignore_index=True)
    write_csv(frame, path)
    return frame


def turning_radius(world: Config) -> float:
    """Radius (m) of the leader's sharpest turn (its largest |Fin1|) in the calibration
    manoeuvre (``auvpaper.sim.calibration``)."""
    leader = world.actions.leader
    sharpest = max(abs(a.fin1) for a in leader)
    rotors = {a.rotor for a in leader if abs(a.fin1) == sharpest}
    return float(np.mean([t.radius_m for t in calibrate(world).turns
                          if abs(t.fin1) == sharpest and t.rotor in rotors]))


def _touches_vehicle(config: Config, name: str) -> bool:
    sweep = _sweep(config, name)
    keys = config_checks.changes(config.merged, sweep, nominal_value(config, name))
    return any(k.startswith("vehicle.") for k in keys)


def per_seed(config: Config, name: str, nominal: pd.DataFrame,
             perturbed: pd.DataFrame) -> pd.DataFrame:
    """Sweep ``name``'s rows per method, seed, task and value, the nominal world's at the
    nominal value, and the mean over the tasks as task ``all``."""
    rows = pd.concat([nominal.assign(value=nominal_value(config, name)), perturbed],
                     ignore_index=True)
    return with_all_tasks(rows, ["method", "seed", "value"], METRICS)


def sweep_table(config: Config, name: str, nominal: pd.DataFrame,
                perturbed: pd.DataFrame) -> pd.DataFrame:
    """Sweep ``name``'s table: per method, task (and ``all``) and value, the mean of each
    metric over seeds with its CI; ``nominal`` and ``perturbed`` are ``run_world``
    rows of the nominal world and of the sweep's world."""
    sweep = _sweep(config, name)
    nominal_v = nominal_value(config, name)
    seeds = per_seed(config, name, nominal, perturbed)
    radius = ({v: turning_radius(world_config(config, name, v))
               for v in config.robustness.sweeps[name].values}
              if _touches_vehicle(config, name) else {})

    def describe(key: dict, g: pd.DataFrame) -> dict:
        value = key["value"]
        return {"sweep": name, "nominal": config_checks.is_nominal(value, nominal_v),
                "extrapolation": sweeps.is_extrapolation(config.merged, sweep, value),
                "seeds": len(g)} | ({"turning_radius_m": radius[value]} if radius else {})

    keys = ["method", "task", "value"]
    table = ci_table(config, seeds, keys, METRICS, describe)
    table = table[["sweep", *[c for c in table.columns if c != "sweep"]]]
    return sort_by_task(table, keys, config.evaluation.tasks)


def summary(tables: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Per method, sweep and metric (the mean over the tasks): the nominal value, the mean over
    the sweep's values and the worst case with the value where it occurs."""
    rows = []
    for name, table in tables.items():
        t = table[table.task == ALL_TASKS]
        for method, g in t.groupby("method", sort=False):
            for metric, worst in METRICS.items():
                at = g[metric].idxmin() if worst == "min" else g[metric].idxmax()
                rows.append({"method": method, "sweep": name, "metric": metric,
                             "nominal": float(g.loc[g.nominal, metric].iloc[0]),
                             "mean": float(g[metric].mean()), "worst": float(g.loc[at, metric]),
                             "worst_value": float(g.loc[at, "value"]),
                             "worst_is_extrapolation": bool(g.loc[at, "extrapolation"])})
    return pd.DataFrame(rows)


def degradation(config: Config, worlds: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Beyond the paper (docs/robustness.md): per sweep, which method degrades less. A seed's
    degradation is its nominal success rate (all tasks) minus its mean over the sweep's other
    values; MAGAIL-optimal (``roles.imitation_optimal``) is compared with each IPPO baseline
    (``roles.baseline``, ``roles.strong_baseline``) by the claims' statistic and intervals
    (``claims.statistic``, ``claims.bootstrap``): the difference baseline - MAGAIL with its
    CI, and a verdict when the CI excludes 0."""
    roles, th = config.roles, config.claims
    a = roles.imitation_optimal
    rows = []
    for name in config.robustness.sweeps:
        s = per_seed(config, name, worlds[NOMINAL], worlds[name])
        s = s[s.task == ALL_TASKS]
        nominal_v = nominal_value(config, name)
        at_nominal = s.value.map(lambda v, n=nominal_v: config_checks.is_nominal(v, n))
        drop = (s[at_nominal].set_index(["method", "seed"]).success_rate
                - s[~at_nominal].groupby(["method", "seed"]).success_rate.mean())
        for b in dict.fromkeys(m for m in (roles.baseline, roles.strong_baseline) if m):
            if a not in drop.index.get_level_values(0) or b not in drop.index:
                continue
            ga, gb = (run_replicates(config, m, drop[m].index) for m in (a, b))
            d = difference(drop[b].values, drop[a].values, th.bootstrap, th.statistic, gb, ga,
                           drop[b].index, drop[a].index)  # paired by seed
            verdict = (f"{a} degrades less" if d.low > 0 else f"{b} degrades less"
                       if d.high < 0 else "inconclusive")
            rows.append({"sweep": name, "method_a": a, "method_b": b,
                         "statistic": th.statistic,
                         "degradation_a": float(estimate(drop[a], th.bootstrap,
                                                         th.statistic, ga).point),
                         "degradation_b": float(estimate(drop[b], th.bootstrap,
                                                         th.statistic, gb).point),
                         "difference_b_minus_a": d.point, "low": d.low, "high": d.high,
                         "verdict": verdict})
    return pd.DataFrame(rows)


def write_tables(config: Config, worlds: Mapping[str, pd.DataFrame],
                 outputs: Mapping[str, str | os.PathLike], summary_path: str | os.PathLike
                 ) -> dict[str, pd.DataFrame]:
    """Write every sweep's table (``outputs[name]``) and the summary from the ``run_world``
    rows of each world (``worlds[name]``, with ``worlds[NOMINAL]``)."""
    tables = {name: sweep_table(config, name, worlds[NOMINAL], worlds[name])
              for name in config.robustness.sweeps}
    for name, table in tables.items():
        write_csv(table, outputs[name])
    write_csv(summary(tables), summary_path)
    return tables
