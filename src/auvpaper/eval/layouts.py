"""Unseen layouts (SPEC §12, docs/robustness.md; config ``layouts``): every final policy on every
generated layout (``auvpaper.sim.layouts``).

Per family, every run (method x seed) plays the same ``layouts.episodes`` episodes on every
layout (the layout's own rollout seed), all runs in one batch per layout through one stacked
network (``rollout_runs(..., obstacles=...)``). Each run and layout keeps numbers, not traces:
the success rate and, over its successful episodes, the leader's mean path length
(``eval.evaluate.path_length``) and mean route distance g_L (a failed episode's path stops where
it failed); in a family with a ring (dense closure), the share of episodes whose leader went
through the ring, around it, failed or other (``eval.routes``: a smaller ring may be passed
around rather than through, so its level may not be harder). A few example episodes keep their
traces for the figure.

Tables: per family, method and level the mean over seeds (each seed's mean over the level's
layouts) with its CI (``claims.bootstrap``), and the same of the route shares; per
family, which method degrades less (beyond the paper, docs/robustness.md): MAGAIL-optimal
against each IPPO baseline by the claims' statistic and intervals; and the answer for the
dense-closure family: at which ring radius IPPO's success falls to the paper's 43 %.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.data.demos import write_examples
from auvpaper.env.equations import start_positions
from auvpaper.eval.evaluate import path_length, route_distance
from auvpaper.eval.routes import ROUTE_COLUMNS, leader_route
from auvpaper.eval.stats import difference, estimate
from auvpaper.eval.table3 import PAPER_TABLE3
from auvpaper.eval.worlds import World, ci_table, evaluate
from auvpaper.io import write_csv, write_text
from auvpaper.pipeline.study import run_replicates
from auvpaper.sim import layouts

if TYPE_CHECKING:  # the rollout code (numba) loads only where episodes are played
    from auvpaper.rl.actors import Actors
    from auvpaper.rl.rollout import Episode

METRICS = ("success_rate", "path_length_leader", "mean_route_distance_leader")
# C9's route keeping, compared over each family's grid (smaller is better)
ROUTE_METRICS = {"path_length_leader": "path", "mean_route_distance_leader": "route"}
PAPER_IPPO_DENSE_CLOSURE = PAPER_TABLE3[("dense_closure", "IPPO")]  # the paper's 43 %
QUESTION_FAMILY = "dense_closure"


def example_levels(values: tuple[float, ...], family: str) -> list[float]:
    """The levels whose layout 0 the examples figure shows: the middle and the hardest one."""
    ordered = sorted(values, key=lambda v: layouts.HARDER[family] * v)
    return list(dict.fromkeys([ordered[(len(ordered) - 1) // 2], ordered[-1]]))


def run_metrics(episodes: list[Episode], world: World) -> dict[str, float]:
    """Success rate, and over the successful episodes the leader's mean path length (m) and
    mean route distance g_L (m; C9's two measures of route keeping); in a world with a ring,
    the share of each of the leader's routes past it (``eval.routes.ROUTE_COLUMNS``)."""
    won = [e for e in episodes if e.success]
    paths = [path_length(e.trace["position"][0]) for e in won]
    route = [route_distance(e) for e in won]
    out = {"success_rate": float(np.mean([e.success for e in episodes])),
           "path_length_leader": float(np.mean(paths)) if won else float("nan"),
           "mean_route_distance_leader": float(np.mean(route)) if won else float("nan")}
    if world.ring is not None:
        out |= pd.DataFrame([leader_route(e.trace["position"][0], world.ring, e.success,
                                          world.rotation) for e in episodes]).mean().to_dict()
    return out


def evaluate_family(config: Config, family: str, policies: Mapping[tuple[str, int], Actors],
                    examples: str | os.PathLike | None = None) -> pd.DataFrame:
    """One row per run (method, seed) and layout of ``family``; with ``examples``, episode 0 of
    each method's first seed on layout 0 of the ``example_levels`` is written there (HDF5, the
    demonstration layout; attribute ``examples``: each one's label and obstacles)."""
    lay, ev = config.layouts, config.evaluation
    shown_levels = example_levels(lay.families[family].values, family)
    worlds = [World(config, lay.episodes, layout.seed, obstacles=layout.obstacles,
                    labels={"family": family, "value": layout.value, "index": layout.index,
                            "obstacles": len(layout.obstacles), "draws": layout.draws},
                    example=({"family": layout.family, "value": layout.value,
                              "index": layout.index, "obstacles": layout.obstacles.tolist()}
                             if layout.index == 0 and layout.value in shown_levels else None),
                    ring=layout.ring, rotation=layout.rotation)
              for layout in layouts.family_layouts(config, family, start_positions(config))]
    rows, shown = evaluate(policies, worlds, lambda eps, w: [({}, run_metrics(eps, w))],
                           ev.greedy)
    if examples is not None:
        write_examples(examples, shown, config, config.layouts.seed, "layout_examples")
    return rows


def per_seed(rows: pd.DataFrame) -> pd.DataFrame:
    """Each run's mean over a level's layouts (path length over the layouts with a success),
    with the episodes behind its success rate summed."""
    groups = rows.groupby(["family", "method", "seed", "value"], as_index=False)
    out = groups[list(METRICS)].mean()
    if "episodes" in rows:
        out["episodes"] = groups["episodes"].sum()["episodes"].to_numpy()
    return out


def family_table(config: Config, rows: pd.DataFrame) -> pd.DataFrame:
    """Per family, method and level: each metric's mean over seeds with its CI, the
    level's opening width (wall, dense closure) and the layouts behind it."""
    layouts_per = rows.groupby(["family", "value"])["index"].nunique()

    def describe(key: dict, g: pd.DataFrame) -> dict:
        width = layouts.opening_width(config, key["family"], key["value"])
        return {"opening_width_m": np.nan if width is None else width,
                "layouts": int(layouts_per[(key["family"], key["value"])]), "seeds": len(g)}

    return ci_table(config, per_seed(rows), ["family", "method", "value"], METRICS, describe,
                    sort=True)


def route_table(config: Config, rows: pd.DataFrame) -> pd.DataFrame:
    """Per family with a ring, method and level: each route's share of the episodes (each
    seed's mean over the level's layouts), the mean over seeds with its CI."""
    keys = ["family", "method", "value"]
    if ROUTE_COLUMNS[0] not in rows:  # no family with a ring
        return pd.DataFrame(columns=[*keys, "seeds", *ROUTE_COLUMNS])
    ring = rows.dropna(subset=[ROUTE_COLUMNS[0]])
    per = ring.groupby(["family", "method", "seed", "value"], as_index=False)[
        list(ROUTE_COLUMNS)].mean()
    return ci_table(config, per, keys, ROUTE_COLUMNS, sort=True)


def _verdict(d, better: str, worse: str) -> str:
    return better if d.low > 0 else worse if d.high < 0 else "inconclusive"


def degradation(config: Config, rows: pd.DataFrame) -> pd.DataFrame:
    """Beyond the paper: per family, MAGAIL-optimal (``roles.imitation_optimal``)
    against each IPPO baseline (``roles.baseline``, ``roles.strong_baseline``). A seed's
    degradation is its success at the easiest level minus its mean over the others; its grid
    mean, the mean over all levels. Both compared by ``claims.statistic`` with the claims'
    interval (``stats.difference``, paired by seed), with a verdict when the CI excludes 0;
    and C9's route keeping over the grid: the leader's path length and route distance (each
    seed's mean over the levels, successful episodes), a - b with its CI."""
    roles, th = config.roles, config.claims
    a = roles.imitation_optimal
    s = per_seed(rows)
    out = []
    for family, g in s.groupby("family", sort=False):
        easiest = min(g.value, key=lambda v, f=family: layouts.HARDER[f] * v)
        wide = g.pivot_table(index=["method", "seed"], columns="value", values="success_rate")
        grid = wide.mean(axis=1)
        drop = wide[easiest] - wide.drop(columns=easiest).mean(axis=1) if wide.shape[1] > 1 \
            else wide[easiest] * np.nan
        route = {k: g.groupby(["method", "seed"])[metric].mean()  # NaN: no success at all
                 for metric, k in ROUTE_METRICS.items()}
        methods = set(wide.index.get_level_values(0))
        for b in dict.fromkeys(m for m in (roles.baseline, roles.strong_baseline) if m):
            if a not in methods or b not in methods:
                continue
            def diff(x, y, m, n):  # x of method m minus y of method n, paired by seed
                return difference(x.values, y.values, th.bootstrap, th.statistic,
                                  run_replicates(config, m, x.index),
                                  run_replicates(config, n, y.index), x.index, y.index)

            dg = diff(grid[a], grid[b], a, b)
            dd = diff(drop[b], drop[a], b, a)
            kept = {}
            for k, v in route.items():
                dk = diff(v[a], v[b], a, b)
                kept |= {f"{k}_a_minus_b": dk.point, f"{k}_low": dk.low, f"{k}_high": dk.high,
                         f"{k}_verdict": _verdict(dk, f"{b} smaller", f"{a} smaller")}
            out.append({
                "family": family, "method_a": a, "method_b": b, "statistic": th.statistic,
                "easiest_value": easiest,
                "grid_a": estimate(grid[a], th.bootstrap, th.statistic).point,
                "grid_b": estimate(grid[b], th.bootstrap, th.statistic).point,
                "grid_a_minus_b": dg.point, "grid_low": dg.low, "grid_high": dg.high,
                "grid_verdict": _verdict(dg, f"{a} higher", f"{b} higher"),
                "degradation_a": estimate(drop[a], th.bootstrap, th.statistic).point,
                "degradation_b": estimate(drop[b], th.bootstrap, th.statistic).point,
                "degradation_b_minus_a": dd.point, "low": dd.low, "high": dd.high,
                "verdict": _verdict(dd, f"{a} degrades less", f"{b} degrades less"),
                **kept})
    return pd.DataFrame(out)


def crossing(values: np.ndarray, success: np.ndarray, family: str,
             level: float) -> float | None:
    """The parameter at which ``success`` first falls below ``level`` going from the easiest
    value to the hardest, interpolated linearly between the two levels around it; the easiest
    value if it starts below; None if it never falls below."""
    order = np.argsort(layouts.HARDER[family] * np.asarray(values, float))
    v, s = np.asarray(values, float)[order], np.asarray(success, float)[order]
    if s[0] < level:
        return float(v[0])
    for k in range(1, len(v)):
        if s[k] < level:
            return float(v[k - 1] + (s[k - 1] - level) / (s[k - 1] - s[k]) * (v[k] - v[k - 1]))
    return None


def answer(config: Config, table: pd.DataFrame, degraded: pd.DataFrame) -> pd.DataFrame:
    """The issue's question for the dense-closure family: per compared method, where its mean
    success (and each CI bound) falls to the paper's 43 %, as a ring radius and opening width;
    with the degradation verdict against MAGAIL."""
    roles = config.roles
    t = table[table.family == QUESTION_FAMILY]
    out = []
    for method in dict.fromkeys(m for m in (roles.baseline, roles.imitation_optimal,
                                            roles.strong_baseline) if m):
        g = t[t.method == method].sort_values("value")
        if g.empty:
            continue
        at = {k: crossing(g.value.values, g[col].values, QUESTION_FAMILY,
                          PAPER_IPPO_DENSE_CLOSURE)
              for k, col in (("mean", "success_rate"), ("low", "success_rate_low"),
                             ("high", "success_rate_high"))}
        worst = g.loc[g.success_rate.idxmin()]
        easiest = g.loc[(layouts.HARDER[QUESTION_FAMILY] * g.value).idxmin()]
        row = {"family": QUESTION_FAMILY, "method": method, "level": PAPER_IPPO_DENSE_CLOSURE,
               "radius_m": at["mean"], "radius_m_ci_low_band": at["low"],
               "radius_m_ci_high_band": at["high"],
               "opening_width_m": (np.nan if at["mean"] is None else
                                   layouts.opening_width(config, QUESTION_FAMILY, at["mean"])),
               "values": f"{g.value.min():g}-{g.value.max():g}",
               "lowest_success": float(worst.success_rate),
               "lowest_success_low": float(worst.success_rate_low),
               "lowest_success_high": float(worst.success_rate_high),
               "lowest_at": float(worst.value),
               "below_at_easiest": bool(easiest.success_rate < PAPER_IPPO_DENSE_CLOSURE)}
        d = degraded[(degraded.family == QUESTION_FAMILY) & (degraded.method_b == method)]
        if len(d):
            row["degradation_verdict"] = d.verdict.iloc[0]
        out.append(row)
    return pd.DataFrame(out)


def _pct(x: float) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{100 * x:.0f} %"


def answer_markdown(config: Config, table: pd.DataFrame, answered: pd.DataFrame,
                    degraded: pd.DataFrame, routes: pd.DataFrame) -> str:
    """The answer as markdown: the dense-closure table of the compared methods (with the
    leader's routes past the ring), where each falls to 43 %, and the degradation verdicts of
    every family."""
    roles = config.roles
    methods = [m for m in (roles.baseline, roles.imitation_optimal, roles.strong_baseline) if m]
    t = table[(table.family == QUESTION_FAMILY) & table.method.isin(methods)]
    shares = routes[routes.family == QUESTION_FAMILY].set_index(["method", "value"])
    lines = [f"Dense-closure family ({layouts.PARAMETERS[QUESTION_FAMILY]}; opening width "
             "beyond the failure distance): success rate, mean over seeds [95 % CI], the "
             "leader's path length and mean route distance g_L over successful episodes, and "
             "the share of episodes in which the leader went through the ring or around it.", "",
             "| method | radius (m) | opening (m) | success | leader path (m) | g_L (m) | "
             "through / around |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for _, r in t.sort_values(["method", "value"], ascending=[True, False]).iterrows():
        s = shares.loc[(r.method, r.value)] if (r.method, r.value) in shares.index else None
        passed = "–" if s is None else f"{_pct(s.route_through)} / {_pct(s.route_around)}"
        lines.append(f"| {r.method} | {r.value:g} | {r.opening_width_m:.1f} | "
                     f"{_pct(r.success_rate)} [{_pct(r.success_rate_low)}, "
                     f"{_pct(r.success_rate_high)}] | {r.path_length_leader:.1f} | "
                     f"{r.mean_route_distance_leader:.2f} | {passed} |")
    lines.append("")
    for _, r in answered.iterrows():
        if r.radius_m is None or not np.isfinite(r.radius_m):
            lines.append(f"- {r.method}: never falls to {_pct(r.level)} within radius "
                         f"{r['values']} m (lowest {_pct(r.lowest_success)} "
                         f"[{_pct(r.lowest_success_low)}, {_pct(r.lowest_success_high)}] at "
                         f"{r.lowest_at:g} m).")
        elif r.below_at_easiest:
            lines.append(f"- {r.method}: below {_pct(r.level)} already at the easiest level, "
                         f"radius {r.radius_m:g} m.")
        else:
            band = [x for x in (r.radius_m_ci_low_band, r.radius_m_ci_high_band)
                    if x is not None and np.isfinite(x)]
            span = (f" (CI band crossings: {', '.join(f'{x:.1f}' for x in band)} m)"
                    if band else "")
            lines.append(f"- {r.method}: falls to {_pct(r.level)} at radius "
                         f"{r.radius_m:.1f} m, opening {r.opening_width_m:.1f} m{span}.")
    lines += ["", "Which method degrades less (easiest level minus the mean of the others, "
              f"{config.claims.statistic} over seeds, 95 % CI of the difference):", ""]
    for _, d in degraded.iterrows():
        lines.append(f"- {d.family}: {d.method_a} {_pct(d.degradation_a)} vs {d.method_b} "
                     f"{_pct(d.degradation_b)}; difference {100 * d.degradation_b_minus_a:+.0f} "
                     f"points [{100 * d.low:+.0f}, {100 * d.high:+.0f}]: {d.verdict}; mean "
                     f"over the grid {_pct(d.grid_a)} vs {_pct(d.grid_b)}: {d.grid_verdict}; "
                     f"leader path a - b {d.path_a_minus_b:+.1f} m [{d.path_low:+.1f}, "
                     f"{d.path_high:+.1f}]: {d.path_verdict}; route distance "
                     f"{d.route_a_minus_b:+.2f} m [{d.route_low:+.2f}, {d.route_high:+.2f}]: "
                     f"{d.route_verdict}.")
    return "\n".join(lines) + "\n"


def write_tables(config: Config, rows: pd.DataFrame, outputs: Mapping[str, str | os.PathLike],
                 degradation_path: str | os.PathLike, answer_csv: str | os.PathLike,
                 answer_md: str | os.PathLike, routes_path: str | os.PathLike
                 ) -> dict[str, pd.DataFrame]:
    """Write each family's table (``outputs[family]``), the route shares of the families with a
    ring, the degradation comparison and the answer (CSV and markdown) from the
    ``evaluate_family`` rows of every family."""
    table = family_table(config, rows)
    for family, path in outputs.items():
        write_csv(table[table.family == family], path)
    routes = route_table(config, rows)
    write_csv(routes, routes_path)
    degraded = degradation(config, rows)
    write_csv(degraded, degradation_path)
    answered = answer(config, table, degraded)
    write_csv(answered, answer_csv)
    write_text(answer_md, answer_markdown(config, table, answered, degraded, routes))
    return {"table": table, "degradation": degraded, "answer": answered, "routes": routes}
