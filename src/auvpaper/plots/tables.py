"""Table 3: success rates of the final policies on the three tasks, with a 95 % bootstrap CI
over seeds per cell (:mod:`auvpaper.eval.table3`), beside the paper's."""

from __future__ import annotations

import os

import pandas as pd

from auvpaper.eval.stats import Bootstrap
from auvpaper.eval.table3 import PAPER_ALGORITHMS, PAPER_TABLE3, paper_rate, success_cell
from auvpaper.io import write_text
from auvpaper.plots.style import method_label
from auvpaper.roles import Roles

TABLE3_COLUMNS = ["task", "algorithm", "method", "success_rate", "success_rate_low",
                  "success_rate_high", "episodes", "paper_success_rate", "success_rate_min",
                  "success_rate_max", "seeds", "greedy"]
__all__ = ["PAPER_TABLE3", "TABLE3_COLUMNS", "table3", "write_table3"]


def table3(evaluation: pd.DataFrame, tasks: list[str], roles: Roles,
           settings: Bootstrap) -> pd.DataFrame:
    """One row per (task, paper algorithm): the success rate over seeds with its CI."""
    rows = []
    for task in tasks:
        for role, name in PAPER_ALGORITHMS.items():
            method = getattr(roles, role)
            cell = success_cell(evaluation, method, task, settings)
            e = evaluation[(evaluation.method == method) & (evaluation.task == task)]
            rows.append({"task": task, "algorithm": name, "method": method,
                         "paper_success_rate": paper_rate(task, role),
                         "greedy": bool(e.greedy.iloc[0]), **cell})
    return pd.DataFrame(rows, columns=TABLE3_COLUMNS)


def write_table3(table: pd.DataFrame, csv_path: str | os.PathLike,
                 md_path: str | os.PathLike) -> None:
    write_text(csv_path, table.to_csv(index=False, float_format="%.4g"))
    lines = ["| task | algorithm | success rate (ours) | 95 % CI | range over seeds | episodes | "
             "paper |", "|---|---|---:|---:|---:|---:|---:|"]
    for r in table.itertuples():
        paper = "" if pd.isna(r.paper_success_rate) else f"{100 * r.paper_success_rate:.0f} %"
        ci = ("-" if pd.isna(r.success_rate_low) else
              f"{100 * r.success_rate_low:.1f}-{100 * r.success_rate_high:.1f} %")
        lines.append(f"| {r.task} | {r.algorithm} | {100 * r.success_rate:.1f} % | {ci} | "
                     f"{100 * r.success_rate_min:.0f}-{100 * r.success_rate_max:.0f} % | "
                     f"{r.episodes} | {paper} |")
    greedy = "greedy" if table.greedy.any() else "sampled"
    names = "; ".join(f"{a} = {method_label(m)}" for a, m in
                      dict(zip(table.algorithm, table.method, strict=False)).items())
    lines.append("")
    lines.append(f"Final policies of seeds {table.seeds.iloc[0]}, actions {greedy}; {names}. "
                 "Rate: mean over seeds; CI: 95 % percentile bootstrap over seeds. Paper: Fang "
                 "et al. (2022), Table 3.")
    write_text(md_path, "\n".join(lines) + "\n")
