"""σ_between and σ_within of one imitation method in a run with several seeds per expert (the
inputs of docs/evaluation.md "The design"):

    python docs/design_spreads.py RUN [--method magail_optimal]

RUN: a pipeline folder whose config gives some expert more than one seed, e.g. the default run
with 20 more MAGAIL-optimal seeds (runs.seeds 1-30, three per expert), trained and evaluated by

    snakemake --cores 2 results/eval/magail_optimal/seed{11..30}/metrics.csv \\
        --configfile more_seeds.yaml   # runs: {seeds: [1, ..., 30], seeds_per_job: 10}

Reads each run's curve.csv, its expert's selection.csv and its evaluation metrics.csv.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from auvpaper.config import load_config
from auvpaper.eval.design import variance_components
from auvpaper.eval.summary import expert_returns, summarise_run
from auvpaper.pipeline.study import expert_of

QUANTITIES = ("success_rate", "path_length_leader", "mean_route_distance_leader")


def spreads(run: Path, method: str) -> list[tuple[str, float, float]]:
    """(quantity, σ_between, σ_within) of ``method``'s runs under ``run``/results."""
    r = run / "results"
    experts = list(load_config().experts.seeds)
    seeds = sorted(int(p.name[4:]) for p in (r / "runs" / method).glob("seed*")
                   if (r / "eval" / method / p.name / "metrics.csv").is_file())
    rows, evaluation = [], []
    for s in seeds:
        k = expert_of(s, experts)
        best = expert_returns(r / "experts" / f"e{k}" / "selection.csv", ("leader", "follower"))
        rows += summarise_run(pd.read_csv(r / "runs" / method / f"seed{s}" / "curve.csv"),
                              method, best, k)
        evaluation.append(pd.read_csv(r / "eval" / method / f"seed{s}" / "metrics.csv")
                          .assign(expert=k))
    t, e = pd.DataFrame(rows), pd.concat(evaluation)
    out = [(f"{agent} {col}", *variance_components(g[col], g.expert))
           for agent, g in t.groupby("agent", sort=False)
           for col in ("normalised_final", "auc_normalised")]
    out += [(f"{task} {col}", *variance_components(g[col], g.expert))
            for task, g in e.groupby("task", sort=False) for col in QUANTITIES]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("run", type=Path)
    ap.add_argument("--method", default="magail_optimal")
    args = ap.parse_args()
    table = spreads(args.run, args.method)
    print(f"| quantity ({args.method}) | σ_between | σ_within | ratio |\n|---|---:|---:|---:|")
    for name, b, w in table:
        print(f"| {name} | {b:.3g} | {w:.3g} | {b / w if w else float('nan'):.2f} |")


if __name__ == "__main__":
    main()
