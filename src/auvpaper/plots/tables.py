"""Table 3: success rates of the final policies on the three tasks, beside the paper's."""

from __future__ import annotations

import os

import pandas as pd

from auvpaper.io import write_text

# Paper Table 3 (Fang et al. 2022, §4.4.3), success rate over 100 episodes.
PAPER_TABLE3 = {
    ("original", "MAGAIL"): 1.00, ("original", "IPPO"): 1.00,
    ("continuous", "MAGAIL"): 1.00, ("continuous", "IPPO"): 1.00,
    ("dense_closure", "MAGAIL"): 0.96, ("dense_closure", "IPPO"): 0.43,
}
ALGORITHMS = {"magail_optimal": "MAGAIL", "ippo": "IPPO"}
TABLE3_COLUMNS = ["task", "algorithm", "success_rate", "episodes", "paper_success_rate",
                  "success_rate_min", "success_rate_max", "seeds", "greedy"]


def table3(evaluation: pd.DataFrame, tasks: list[str]) -> pd.DataFrame:
    """One row per (task, algorithm): success rate pooled over seeds (and its range)."""
    rows = []
    for task in tasks:
        for method, name in ALGORITHMS.items():
            e = evaluation[(evaluation.method == method) & (evaluation.task == task)]
            successes = (e.success_rate * e.episodes).sum()
            rows.append({
                "task": task, "algorithm": name,
                "success_rate": successes / e.episodes.sum(),
                "episodes": int(e.episodes.sum()),
                "paper_success_rate": PAPER_TABLE3.get((task, name)),
                "success_rate_min": e.success_rate.min(), "success_rate_max": e.success_rate.max(),
                "seeds": " ".join(str(int(s)) for s in sorted(e.seed)),
                "greedy": bool(e.greedy.iloc[0]),
            })
    return pd.DataFrame(rows, columns=TABLE3_COLUMNS)


def write_table3(table: pd.DataFrame, csv_path: str | os.PathLike,
                 md_path: str | os.PathLike) -> None:
    write_text(csv_path, table.to_csv(index=False, float_format="%.4g"))
    lines = ["| task | algorithm | success rate (ours) | range over seeds | episodes | paper |",
             "|---|---|---:|---:|---:|---:|"]
    for r in table.itertuples():
        paper = "" if pd.isna(r.paper_success_rate) else f"{100 * r.paper_success_rate:.0f} %"
        lines.append(f"| {r.task} | {r.algorithm} | {100 * r.success_rate:.1f} % | "
                     f"{100 * r.success_rate_min:.0f}-{100 * r.success_rate_max:.0f} % | "
                     f"{r.episodes} | {paper} |")
    greedy = "greedy" if table.greedy.any() else "sampled"
    lines.append("")
    lines.append(f"Final policies of seeds {table.seeds.iloc[0]}, actions {greedy}; MAGAIL = "
                 "MAGAIL with optimal demonstrations. Paper: Fang et al. (2022), Table 3.")
    write_text(md_path, "\n".join(lines) + "\n")
