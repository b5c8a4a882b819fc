"""Where the paper's 43 % could come from (SPEC §13, docs/mechanism.md; config ``mechanism``): the
final policies of every method in the dense closure under hypothesis levels.

A level is a config overlay of the world or the evaluation (``mechanism.levels``: the closure's
openings, greedy actions, a shorter time limit, a larger obstacle failure distance), played by
every run (method x seed) on the same ``mechanism.episodes`` episodes; the nominal level is the
world as configured. A retrained level (``mechanism.retrained``: MAGAIL's reward form) is a
study of its own that trains what its overlay changes and shares the rest of the nominal
training (auvpaper.pipeline.derived.retrained_variants); its runs play the nominal world. Each
run and level gives its success rate, the share of episodes that list each failure reason, and
the share of the leader's routes past the ring (``eval.routes``). The table gives, per level,
MAGAIL-optimal's and IPPO's success (``roles``) with their 95 % CIs, the gap between them
(two-level intervals), and whether the level ``reproduces`` the paper's pattern by the rule of
``mechanism.reproduces``, fixed before any level was run.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING

import pandas as pd

from auvpaper.config import ENVIRONMENT_SECTIONS, Config, ConfigError, deep_merge, from_dict
from auvpaper.env.equations import REASON_NAMES
from auvpaper.eval.routes import ROUTE_COLUMNS, leader_route
from auvpaper.eval.stats import difference, estimate
from auvpaper.eval.table3 import PAPER_TABLE3
from auvpaper.eval.worlds import World, ci_table, evaluate, mean_summary
from auvpaper.io import write_csv, write_text
from auvpaper.pipeline.study import run_replicates

if TYPE_CHECKING:  # the rollout code (numba) loads only where episodes are played
    from auvpaper.rl.actors import Actors
    from auvpaper.rl.rollout import Episode

TASK = "dense_closure"
# what an evaluation-only level may change: the world and the evaluation, nothing the training
# read (so the nominal policies are the ones to play)
LEVEL_SECTIONS = (*ENVIRONMENT_SECTIONS, "evaluation")
FAILURES = tuple(n for n in REASON_NAMES.values() if n != "goal")
METRICS = ("success_rate", *ROUTE_COLUMNS, *(f"reason_{n}" for n in FAILURES))
PAPER_GAP = PAPER_TABLE3[(TASK, "MAGAIL")] - PAPER_TABLE3[(TASK, "IPPO")]  # 0.53


def level_config(config: Config, name: str) -> Config:
    """The config of level ``name``: ``mechanism.levels.{name}.changes`` deep-merged over the
    study's config; an overlay of a section the training reads is an error naming the level.
    A retrained level (``mechanism.retrained``) plays in the study's world."""
    if name in config.mechanism.retrained:  # its own policies, in the nominal world
        return config
    where = f"{config.source}: config key mechanism.levels.{name}.changes"
    changes = config.mechanism.levels[name].changes or {}
    bad = sorted(set(changes) - set(LEVEL_SECTIONS))
    if bad:
        raise ConfigError(f"{where}: sections {bad} are not the world's or the evaluation's "
                          f"({', '.join(LEVEL_SECTIONS)}); a level replays the trained policies")
    if not changes:
        return config
    return from_dict(deep_merge(config.merged, changes), source=where, study=False)


def episode_metrics(e: Episode, world: World) -> dict[str, float]:
    """One episode: success, the leader's route past the world's ring, its reasons."""
    return {"success_rate": float(e.success),
            **leader_route(e.trace["position"][0], world.ring, e.success, world.rotation),
            **{f"reason_{n}": float(n in e.reasons) for n in FAILURES}}


def run_levels(config: Config, policies: Mapping[tuple[str, int], Actors],
               path: str | os.PathLike, levels: list[str] | None = None,
               policy_episodes: Mapping[tuple[str, int], int] | None = None) -> pd.DataFrame:
    """The ``levels`` (default: every level), every run: one row per run and level (means over
    the episodes), to ``path``; with ``policy_episodes``, the training episode each run's
    policy was saved at (column ``policy_episode``: a budget level's snapshots)."""
    m = config.mechanism
    frames = []
    for name in levels or list(m.levels):
        world = level_config(config, name)
        rows, _ = evaluate(policies, [World(world, m.episodes, m.seed, TASK,
                                            labels={"level": name},
                                            ring=world.tasks[TASK].rings[0])],
                           mean_summary(episode_metrics), world.evaluation.greedy)
        frames.append(rows)
    frame = pd.concat(frames, ignore_index=True)
    if policy_episodes is not None:
        frame["policy_episode"] = [policy_episodes[(m, s)]
                                   for m, s in zip(frame.method, frame.seed, strict=True)]
    write_csv(frame, path)
    return frame


def level_budget(config: Config, name: str) -> float:
    """The share of training level ``name``'s policies had (1: the final ones)."""
    m = config.mechanism  # this level's entry only (a job of one level reads no other)
    return (m.levels[name] if name in m.levels else m.retrained[name]).budget


def reproduces(magail: float, ippo: float, gap_low: float, config: Config) -> bool:
    """The paper's dense-closure pattern by the rule fixed before running
    (``mechanism.reproduces``): MAGAIL at least ``magail_min``, IPPO at most ``ippo_max``, and
    the lower CI bound of MAGAIL - IPPO above ``gap_low_min``."""
    rule = config.mechanism.reproduces
    return bool(magail >= rule.magail_min and ippo <= rule.ippo_max
                and gap_low > rule.gap_low_min)


def all_levels(config: Config) -> dict:
    """Every level, evaluation-only (``mechanism.levels``) then retrained, by name."""
    return {**config.mechanism.levels, **config.mechanism.retrained}


def gap_table(config: Config, rows: pd.DataFrame) -> pd.DataFrame:
    """Per level: what it changes, MAGAIL-optimal's and IPPO's success with CIs, their gap with
    its CI, the leader's share of routes through the ring, and ``reproduces``."""
    a, b = config.roles.imitation_optimal, config.roles.baseline
    settings, out = config.claims.bootstrap, []
    missing = [n for n in all_levels(config) if n not in set(rows.level)]
    if missing:
        raise ValueError(f"no rows of mechanism levels {missing} (config mechanism.levels, "
                         "mechanism.retrained)")
    for name, level in all_levels(config).items():
        g = rows[rows.level == name]
        ga, gb = g[g.method == a], g[g.method == b]
        episodes = config.mechanism.episodes  # per run and level
        ra, rb = run_replicates(config, a, ga.seed), run_replicates(config, b, gb.seed)
        ea = estimate(ga.success_rate, settings, "mean", ra, episodes)
        eb = estimate(gb.success_rate, settings, "mean", rb, episodes)
        gap = difference(ga.success_rate, gb.success_rate, settings, "mean", ra, rb,
                         ga.seed, gb.seed, episodes)
        out.append({"level": name, "what": level.what,
                    "retrained": name in config.mechanism.retrained,
                    "magail": ea.mean, "magail_low": ea.low, "magail_high": ea.high,
                    "ippo": eb.mean, "ippo_low": eb.low, "ippo_high": eb.high,
                    "gap": gap.point, "gap_low": gap.low, "gap_high": gap.high,
                    "magail_through": ga.route_through.mean(),
                    "ippo_through": gb.route_through.mean(),
                    "seeds": min(len(ga), len(gb)),
                    "reproduces": reproduces(ea.mean, eb.mean, gap.low, config)})
    return pd.DataFrame(out)


def markdown(config: Config, table: pd.DataFrame) -> str:
    """The gap table as Markdown, with the rule it was judged by."""
    rule = config.mechanism.reproduces
    pct = lambda v: f"{100 * v:.1f}"  # noqa: E731
    lines = ["| level | what changes | MAGAIL-optimal | IPPO | gap MAGAIL - IPPO (points) | "
             "through the ring (MAGAIL / IPPO) | reproduces |",
             "|---|---|---:|---:|---:|---:|---|"]
    for r in table.itertuples():
        lines.append(
            f"| {r.level}{' (retrained)' if r.retrained else ''} | {r.what} | "
            f"{pct(r.magail)} % [{pct(r.magail_low)}, "
            f"{pct(r.magail_high)}] | {pct(r.ippo)} % [{pct(r.ippo_low)}, {pct(r.ippo_high)}] | "
            f"{100 * r.gap:+.1f} [{100 * r.gap_low:+.1f}, {100 * r.gap_high:+.1f}] | "
            f"{pct(r.magail_through)} / {pct(r.ippo_through)} % | "
            f"{'**yes**' if r.reproduces else 'no'} |")
    lines += ["", f"Dense closure, {config.mechanism.episodes} episodes per run and level, "
              f"final policies of seeds {' '.join(str(s) for s in config.runs.seeds)}; mean over "
              "seeds [95 % CI: over expert replicates for MAGAIL, seeds for "
              "IPPO, with the episodes' binomial noise]. Paper: MAGAIL 96 %, IPPO 43 %, a gap of "
              f"{100 * PAPER_GAP:.0f} points. Reproduces (rule fixed before any level ran, "
              f"config mechanism.reproduces): MAGAIL ≥ {pct(rule.magail_min)} %, IPPO ≤ "
              f"{pct(rule.ippo_max)} % and the gap's lower bound above "
              f"{100 * rule.gap_low_min:.0f} points."]
    return "\n".join(lines) + "\n"


def write_tables(config: Config, rows: pd.DataFrame, table_csv, table_md,
                 methods_csv) -> pd.DataFrame:
    """The gap table (CSV and Markdown) and every method's per-level means with CIs."""
    table = gap_table(config, rows)
    write_csv(table, table_csv)
    write_text(table_md, markdown(config, table))
    order = {name: i for i, name in enumerate(all_levels(config))}
    per_method = ci_table(config, rows, ["level", "method"], METRICS)
    per_method = per_method.sort_values(["level", "method"], key=lambda c: c.map(order)
                                        if c.name == "level" else c, ignore_index=True)
    write_csv(per_method, methods_csv)
    return table
