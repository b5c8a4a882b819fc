"""Hypothesis 1 of the dense-closure gap (docs/mechanism.md, config ``mechanism.more_seeds``):
the draw at the paper's size.

Every IPPO and MAGAIL-optimal run (the study's seeds and the more seeds of hypothesis 1) plays
the same dense-closure episodes (the mechanism's nominal level). ``per_seed`` gives each run's
success and, for MAGAIL, its expert replicate and that expert's own dense-closure success.
``paper_sized`` draws studies of the paper's size from them: one expert replicate (uniformly),
``n`` seeds of MAGAIL-optimal among those that imitate it and ``n`` seeds of IPPO (without
replacement; where an expert has fewer than ``n`` seeds, that size is not drawn), and each
method's printed success over ``episodes`` episodes, a binomial draw at the mean of its seeds'
success rates (each rate measured on ``mechanism.episodes`` episodes, so the draw ignores that
rate's own error). It reports how often such a study prints the paper's cells (MAGAIL >= 96 %,
IPPO <= 43 %) and how often it meets the rule's first two points.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.eval.mechanism import TASK
from auvpaper.eval.table3 import PAPER_TABLE3
from auvpaper.io import write_csv, write_text
from auvpaper.pipeline.study import run_expert

PAPER_MAGAIL = PAPER_TABLE3[(TASK, "MAGAIL")]  # 0.96
PAPER_IPPO = PAPER_TABLE3[(TASK, "IPPO")]  # 0.43
SEEDS_PER_STUDY = (1, 3)  # the paper's one, and three


def per_seed(config: Config, rows: pd.DataFrame, evaluation: pd.DataFrame) -> pd.DataFrame:
    """One row per run of the two methods in ``rows`` (``run_levels`` rows of the nominal
    level): method, seed, success; expert replicate and the expert's own dense-closure success
    (``evaluation``: results/eval/summary.csv) for MAGAIL, NaN for IPPO."""
    a, b = config.roles.imitation_optimal, config.roles.baseline
    runs = rows[rows.method.isin([a, b])][["method", "seed", "success_rate"]].copy()
    runs = runs.drop_duplicates(["method", "seed"]).sort_values(["method", "seed"])
    ev = evaluation[(evaluation.method == "expert") & (evaluation.task == TASK)]
    expert_success = dict(zip(ev.seed.astype(int), ev.success_rate, strict=True))
    runs["expert"] = [run_expert(config, m, int(s)) for m, s in zip(runs.method, runs.seed,
                                                                     strict=True)]
    runs["expert_success"] = [expert_success.get(k, np.nan) if k is not None else np.nan
                              for k in runs.expert]
    return runs.reset_index(drop=True)


def _draw_means(rates: np.ndarray, pools: list[np.ndarray], n: int, episodes: int,
                rng: np.random.Generator) -> np.ndarray | None:
    """Per study, the printed success of a method: ``n`` distinct seeds from the study's pool
    (indices into ``rates``), each a binomial draw of ``episodes`` episodes, averaged; None when
    a pool holds fewer than ``n`` seeds (a seed drawn twice is not a study of ``n`` seeds)."""
    if min(len(pool) for pool in pools) < n:
        return None
    out = np.empty(len(pools))
    for i, pool in enumerate(pools):
        chosen = rng.choice(pool, size=n, replace=False)
        out[i] = rng.binomial(episodes, rates[chosen]).mean() / episodes
    return out


def paper_sized(config: Config, seeds: pd.DataFrame, seed: int) -> pd.DataFrame:
    """Per seeds per method (1, the paper's, and 3): the share of drawn paper-sized studies that
    print the paper's cells, that meet the rule's points 1 and 2, and the printed gap's
    median and 5-95 % range (``seeds``: ``per_seed``; ``seed``: the draws' random stream)."""
    m, rule = config.mechanism.more_seeds, config.mechanism.reproduces
    a, b = config.roles.imitation_optimal, config.roles.baseline
    magail, ippo = seeds[seeds.method == a], seeds[seeds.method == b]
    replicates = sorted(int(k) for k in magail.expert.unique())
    rng = np.random.default_rng(seed)
    experts = rng.choice(replicates, size=m.studies)
    magail_rates, ippo_rates = magail.success_rate.to_numpy(), ippo.success_rate.to_numpy()
    by_expert = {k: np.flatnonzero(magail.expert.to_numpy() == k) for k in replicates}
    out = []
    for n in SEEDS_PER_STUDY:
        ours = _draw_means(magail_rates, [by_expert[k] for k in experts], n, m.episodes, rng)
        theirs = _draw_means(ippo_rates, [np.arange(len(ippo))] * m.studies, n, m.episodes,
                             rng)
        if ours is None or theirs is None:  # too few seeds per expert (or of IPPO) for n
            out.append({"seeds_per_method": n, "studies": 0, "episodes": m.episodes,
                        "magail_seeds": len(magail), "ippo_seeds": len(ippo),
                        "fewest_per_expert": min(len(v) for v in by_expert.values())})
            continue
        gap = ours - theirs
        out.append({"seeds_per_method": n, "studies": m.studies, "episodes": m.episodes,
                    "magail_seeds": len(magail), "ippo_seeds": len(ippo),
                    "paper_cells": float(np.mean((ours >= PAPER_MAGAIL) & (theirs <= PAPER_IPPO))),
                    "magail_at_least_paper": float(np.mean(ours >= PAPER_MAGAIL)),
                    "ippo_at_most_paper": float(np.mean(theirs <= PAPER_IPPO)),
                    "rule_points_1_2": float(np.mean((ours >= rule.magail_min)
                                                     & (theirs <= rule.ippo_max))),
                    "gap_median": float(np.median(gap)),
                    "gap_p05": float(np.quantile(gap, 0.05)),
                    "gap_p95": float(np.quantile(gap, 0.95)),
                    "fewest_per_expert": min(len(v) for v in by_expert.values())})
    return pd.DataFrame(out)


def _undrawn(r) -> str | None:
    """Why a row has no studies (too few seeds per expert for its seeds per method), or None."""
    if r.studies:
        return None
    return (f"not drawn: {int(r.fewest_per_expert)} MAGAIL-optimal seed(s) per expert, fewer "
            f"than {r.seeds_per_method}")


def markdown(config: Config, table: pd.DataFrame, seeds: pd.DataFrame) -> str:
    """The paper-sized table, and MAGAIL's seeds by expert beside the expert's own success."""
    pct = lambda v: f"{100 * v:.1f} %"  # noqa: E731
    a = config.roles.imitation_optimal
    lines = ["| seeds per method | studies | prints MAGAIL ≥ 96 % and IPPO ≤ 43 % | MAGAIL ≥ 96 % "
             "| IPPO ≤ 43 % | meets the rule's points 1 and 2 | printed gap, median [5 %, 95 %] |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for r in table.itertuples():
        if _undrawn(r):
            lines.append(f"| {r.seeds_per_method} | 0 | {_undrawn(r)} | | | | |")
            continue
        lines.append(f"| {r.seeds_per_method} | {r.studies} | {pct(r.paper_cells)} | "
                     f"{pct(r.magail_at_least_paper)} | {pct(r.ippo_at_most_paper)} | "
                     f"{pct(r.rule_points_1_2)} | {100 * r.gap_median:+.1f} "
                     f"[{100 * r.gap_p05:+.1f}, {100 * r.gap_p95:+.1f}] points |")
    first = table.iloc[0]
    lines += ["", f"Drawn from {int(first.magail_seeds)} MAGAIL-optimal and "
              f"{int(first.ippo_seeds)} IPPO seeds, each played on {config.mechanism.episodes} "
              f"dense-closure episodes; a study prints {int(first.episodes)} episodes per method. "
              "Paper: MAGAIL 96 %, IPPO 43 %.", "",
              "| expert replicate | the expert's own dense-closure success | "
              "its MAGAIL-optimal seeds | their success: mean, min-max |",
              "|---:|---:|---:|---:|"]
    magail = seeds[seeds.method == a]
    for k, g in magail.groupby("expert"):
        lines.append(f"| e{int(k)} | {pct(g.expert_success.iloc[0])} | {len(g)} | "
                     f"{pct(g.success_rate.mean())}, {pct(g.success_rate.min())}-"
                     f"{pct(g.success_rate.max())} |")
    return "\n".join(lines) + "\n"


def greedy_markdown(table: pd.DataFrame, seeds: pd.DataFrame, config: Config) -> str:
    """The paper-sized draw under greedy actions: the paper's headline as a probability."""
    pct = lambda v: f"{100 * v:.1f} %"  # noqa: E731
    a, b = config.roles.imitation_optimal, config.roles.baseline
    lines = ["", "Under greedy (arg-max) actions (the mechanism's `greedy` level, the study's "
             f"seeds and the more seeds: {int((seeds.method == a).sum())} MAGAIL-optimal, "
             f"{int((seeds.method == b).sum())} IPPO), the share of paper-sized studies that "
             "print the paper's cells:", "",
             "| seeds per method | studies | prints MAGAIL ≥ 96 % and IPPO ≤ 43 % | MAGAIL ≥ 96 % "
             "| IPPO ≤ 43 % |", "|---:|---:|---:|---:|---:|"]
    for r in table.itertuples():
        if _undrawn(r):
            lines.append(f"| {r.seeds_per_method} | 0 | {_undrawn(r)} | | |")
            continue
        lines.append(f"| {r.seeds_per_method} | {r.studies} | {pct(r.paper_cells)} | "
                     f"{pct(r.magail_at_least_paper)} | {pct(r.ippo_at_most_paper)} |")
    return "\n".join(lines) + "\n"


def write_tables(config: Config, rows: pd.DataFrame, evaluation: pd.DataFrame, seeds_csv,
                 table_csv, table_md, greedy: pd.DataFrame | None = None
                 ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """``per_seed`` and ``paper_sized`` (drawn with ``mechanism.seed``), as CSV and Markdown;
    with ``greedy`` (the greedy level's rows) the same draw under greedy actions too (column
    ``actions`` of the table)."""
    seeds = per_seed(config, rows, evaluation)
    table = paper_sized(config, seeds, config.mechanism.seed).assign(actions="sampled")
    text = markdown(config, table, seeds)
    if greedy is not None:
        greedy_seeds = per_seed(config, greedy, evaluation)
        g = paper_sized(config, greedy_seeds, config.mechanism.seed).assign(actions="greedy")
        text += greedy_markdown(g, greedy_seeds, config)
        table = pd.concat([table, g], ignore_index=True)
    write_csv(seeds, seeds_csv)
    write_csv(table, table_csv)
    write_text(table_md, text)
    return seeds, table


def side_by_side(tables: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The paper-sized tables of several draws of the study (``write_tables``' CSV, by draw
    name, nominal first) in one frame: a row per actions and seeds per method, each draw's
    shares in columns ``{draw}_{share}``."""
    if len(tables) < 2:
        raise ValueError(f"side by side needs at least two draws, got {list(tables)}")
    keys = ["actions", "seeds_per_method"]
    columns = ["paper_cells", "magail_at_least_paper", "ippo_at_most_paper", "studies",
               "episodes", "magail_seeds", "ippo_seeds"]
    out = None
    for name, table in tables.items():
        t = table[keys + columns].rename(columns={c: f"{name}_{c}" for c in columns})
        out = t if out is None else out.merge(t, on=keys, how="outer")
    order = {"sampled": 0, "greedy": 1}
    return out.sort_values(keys, key=lambda c: c.map(order) if c.name == "actions" else c,
                           ignore_index=True)


def side_by_side_markdown(frame: pd.DataFrame, draws: list[str]) -> str:
    """``side_by_side`` as Markdown: per draw, the share of paper-sized studies printing both
    of the paper's cells, and in brackets each cell's share alone."""
    pct = lambda v: f"{100 * v:.1f} %"  # noqa: E731
    episodes = int(frame[f"{draws[0]}_episodes"].iloc[0])
    lines = ["The paper-sized draw (hypothesis 1) in each draw of the study: the share of "
             f"studies of the paper's size (one expert, n seeds per method, {episodes} episodes "
             "each) that print MAGAIL ≥ 96 % and IPPO ≤ 43 % (in brackets: MAGAIL ≥ 96 %; "
             "IPPO ≤ 43 %).", "",
             "| actions | seeds per method | " + " | ".join(draws) + " |",
             "|---|---:|" + "---:|" * len(draws)]
    for r in frame.to_dict("records"):
        cells = []
        for d in draws:
            if not r.get(f"{d}_studies"):
                cells.append("not drawn")
                continue
            cells.append(f"**{pct(r[f'{d}_paper_cells'])}** "
                         f"({pct(r[f'{d}_magail_at_least_paper'])}; "
                         f"{pct(r[f'{d}_ippo_at_most_paper'])})")
        lines.append(f"| {r['actions']} | {int(r['seeds_per_method'])} | " + " | ".join(cells)
                     + " |")
    first = frame.iloc[0]
    seeds = "; ".join(f"{d} {int(first[f'{d}_magail_seeds'])} and {int(first[f'{d}_ippo_seeds'])}"
                      for d in draws)
    lines += ["", f"Drawn from the MAGAIL-optimal and IPPO seeds of each draw ({seeds}); the "
              "draws share no seed and no expert."]
    return "\n".join(lines) + "\n"
