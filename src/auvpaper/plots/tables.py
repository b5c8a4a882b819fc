"""The tables as files: Table 3 (success rates of the final policies on the three tasks, with a
95 % bootstrap CI over seeds per cell (:mod:`auvpaper.eval.table3`), beside the paper's) and
the claims table in markdown (:mod:`auvpaper.eval.verdicts`)."""

from __future__ import annotations

import os

import pandas as pd

from auvpaper.config import Roles, Thresholds  # config keys roles, claims
from auvpaper.eval.experts import experts_markdown
from auvpaper.eval.stats import Bootstrap
from auvpaper.eval.table3 import PAPER_ALGORITHMS, PAPER_TABLE3, paper_rate, success_cell
from auvpaper.io import write_text
from auvpaper.plots.style import method_label
from auvpaper.study import eval_dir, expert_dir

TABLE3_COLUMNS = ["task", "algorithm", "method", "success_rate", "success_rate_low",
                  "success_rate_high", "episodes", "paper_success_rate", "success_rate_min",
                  "success_rate_max", "seeds", "greedy"]
__all__ = ["PAPER_TABLE3", "TABLE3_COLUMNS", "claims_markdown", "formations_markdown", "table3",
           "write_matrix", "write_table3", "write_table3_studies"]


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


def _ci(r) -> str:
    if pd.isna(r.success_rate_low):
        return "-"
    return f"{100 * r.success_rate_low:.1f}-{100 * r.success_rate_high:.1f} %"


def _paper(r) -> str:
    return "" if pd.isna(r.paper_success_rate) else f"{100 * r.paper_success_rate:.0f} %"


def write_table3(table: pd.DataFrame, csv_path: str | os.PathLike,
                 md_path: str | os.PathLike) -> None:
    write_text(csv_path, table.to_csv(index=False, float_format="%.4g"))
    lines = ["| task | algorithm | success rate (ours) | 95 % CI | range over seeds | episodes | "
             "paper |", "|---|---|---:|---:|---:|---:|---:|"]
    for r in table.itertuples():
        lines.append(f"| {r.task} | {r.algorithm} | {100 * r.success_rate:.1f} % | {_ci(r)} | "
                     f"{100 * r.success_rate_min:.0f}-{100 * r.success_rate_max:.0f} % | "
                     f"{r.episodes} | {_paper(r)} |")
    greedy = "greedy" if table.greedy.any() else "sampled"
    names = "; ".join(f"{a} = {method_label(m)}" for a, m in
                      dict(zip(table.algorithm, table.method, strict=False)).items())
    lines.append("")
    lines.append(f"Final policies of seeds {table.seeds.iloc[0]}, actions {greedy}; {names}. "
                 "Rate: mean over seeds; CI: 95 % percentile bootstrap over seeds. Paper: Fang "
                 "et al. (2022), Table 3.")
    write_text(md_path, "\n".join(lines) + "\n")


def write_table3_studies(tables: dict[str, pd.DataFrame], md_path: str | os.PathLike) -> None:
    """Table 3 of every study (nominal first, then the variants) beside the paper's."""
    names = list(tables)
    lines = ["| task | algorithm | " + " | ".join(names) + " | paper |",
             "|---|---|" + "---:|" * (len(names) + 1)]
    for r in tables[names[0]].itertuples():
        cells = []
        for name in names:
            t = tables[name]
            m = list(t[(t.task == r.task) & (t.algorithm == r.algorithm)].itertuples())
            cells.append(f"{100 * m[0].success_rate:.1f} % ({_ci(m[0])})" if m else "")
        lines.append(f"| {r.task} | {r.algorithm} | " + " | ".join(cells) + f" | {_paper(r)} |")
    lines += ["", "Success rate, mean over seeds (95 % percentile bootstrap CI over seeds) of "
              "each study's final policies; the studies' seeds differ (see their table3.csv)."]
    write_text(md_path, "\n".join(lines) + "\n")


def write_matrix(matrix: pd.DataFrame, reasons: dict[str, str], csv_path: str | os.PathLike,
                 md_path: str | os.PathLike) -> None:
    """The verdict matrix (auvpaper.eval.matrix) as CSV and markdown; ``reasons``: each study
    (nominal first) and why it exists."""
    studies = list(reasons)
    write_text(csv_path, matrix.to_csv(index=False))
    lines = ["Each cell: the verdict, then the claim's first part with its 95 % CI over seeds. "
             "robust: the same verdict in every study.", "",
             "| claim | " + " | ".join(studies) + " | robust |",
             "|---|" + "---|" * len(studies) + "---|"]
    for _, r in matrix.iterrows():
        cells = [f"**{r[f'{s}_verdict']}** {r[f'{s}_estimate']}".strip() for s in studies]
        lines.append(f"| {r.claim} | " + " | ".join(cells)
                     + f" | {'yes' if r.robust else 'no'} |")
    lines += ["", "What each study could resolve: the detectable difference of each open part (its "
              "95 % CI half-width; empty where every part was decided).", "",
              "| claim | " + " | ".join(studies) + " |", "|---|" + "---|" * len(studies)]
    for _, r in matrix.iterrows():
        lines.append(f"| {r.claim} | "
                     + " | ".join(str(r[f"{s}_detectable"]).replace("|", "\\|") for s in studies)
                     + " |")
    lines += ["", "Studies:", ""] + [f"- `{s}`: {why}" for s, why in reasons.items()]
    write_text(md_path, "\n".join(lines) + "\n")


def claims_markdown(table: pd.DataFrame, thresholds: Thresholds,
                    experts: pd.DataFrame | None = None) -> str:
    """The claims table, the replication check and the verdict rule in markdown; with
    ``experts`` (results/summary/experts.csv) also the expert replicates' spread, which the
    normalised scores and C4 are measured against."""
    def cell(text) -> str:
        return str(text).replace("|", "\\|")

    lines = ["| claim | statement | ours | 95 % CI | P(improvement) [95 % CI] | paper | verdict |",
             "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.claim} | {cell(r.statement)} | {cell(r.ours)} | {cell(r.ci)} | "
                     f"{cell(r.p_improvement)} | {cell(r.paper)} | **{r.verdict}** |")
    seeds = table.seeds.iloc[0] if len(table) else ""
    lines += ["", f"Replication check: seeds {seeds}; first half "
              f"{table.first_half.iloc[0] if len(table) else ''}, second half "
              f"{table.second_half.iloc[0] if len(table) else ''}.", "",
              "| claim | verdict | first half | second half | stable | per expert replicate "
              "(first part's estimate, verdict) | replicates agree | detectable difference "
              "(open parts: CI half-width) |", "|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.claim} | {r.verdict} | {r.verdict_first_half} | "
                     f"{r.verdict_second_half} | {'yes' if r.stable else '**no**'} | "
                     f"{cell(r.replicates)} | {'yes' if r.replicates_agree else '**no**'} | "
                     f"{cell(r.detectable)} |")
    b = thresholds.bootstrap
    lines += ["", f"Verdict rule: each part of a claim has a {100 * b.confidence:.0f} % "
              f"percentile bootstrap CI over seeds ({b.resamples} resamples, seed {b.seed}) of "
              f"the {thresholds.statistic} (Table 3 cells: the mean); a claim is supported when "
              "every part's CI lies on the claim's side, not supported when some part's CI lies "
              "wholly on the other side, inconclusive otherwise. Stable: neither half of the "
              "seeds has a CI or a point estimate on the other side from the whole's estimate. "
              f"Thresholds (config claims): success rate > {thresholds.success_rate}, mean "
              f"|g_F - 15| < {thresholds.follower_distance_error_m} m, Table 3 within "
              f"{100 * thresholds.table3_points:.0f} points, at most "
              f"{100 * thresholds.above_expert:.0f} % above the demonstrating expert, "
              f"'comparable' within {thresholds.comparable_margin} of the expert's return "
              "(auvpaper/eval/claims.py)."]
    if experts is not None:
        lines += ["", "Expert replicates (`results/summary/experts.csv`): each replicate's "
                  "optimal and sub-optimal pair as selected (joint rollouts, "
                  f"`{expert_dir('{k}')}/selection.csv`) and the optimal pair's evaluation "
                  f"(`{eval_dir('expert', '{k}')}/metrics.csv`); then the mean, min, max and "
                  "standard deviation over the replicates. Every imitation run is normalised "
                  "by its own replicate's optimal return, IPPO by their mean.", "",
                  experts_markdown(experts).rstrip()]
    return "\n".join(lines) + "\n"


def formations_markdown(table: pd.DataFrame, reasons: dict[str, str],
                        md_path: str | os.PathLike) -> None:
    """Trained formations against the zero-shot columns (``eval.columns.compare_trained``):
    a row per formation, method and quantity, each side's mean (95 % CI over seeds) and
    trained - zero-shot with its CI and verdict."""
    def cell(r, side: str, success: bool) -> str:
        mean, low, high = (getattr(r, side if side else "difference"),
                           getattr(r, f"{side}_low" if side else "low"),
                           getattr(r, f"{side}_high" if side else "high"))
        if success:  # rates in %, their difference in points
            return f"{100 * mean:+.1f} [{100 * low:+.1f}, {100 * high:+.1f}] points" if not side \
                else f"{100 * mean:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"
        sign = "+" if not side else ""
        return f"{mean:{sign}.4f} [{low:{sign}.4f}, {high:{sign}.4f}]"

    lines = ["| formation | method | quantity | zero-shot | trained | trained − zero-shot | "
             "verdict |", "|---|---|---|---:|---:|---:|---|"]
    for r in table.itertuples():
        success = r.quantity == "success_rate"
        what = ("success of the formation" if success
                else f"tracking error e_t, follower {r.position}")
        lines.append(f"| {r.formation} | {method_label(r.method)} | {what} | "
                     f"{cell(r, 'zero_shot', success)} | {cell(r, 'trained', success)} | "
                     f"{cell(r, '', success)} | {r.verdict} |")
    lines += ["", "All evaluation tasks; mean over seeds (95 % percentile bootstrap CI). "
              "Zero-shot: the one-follower policies of the nominal study with the follower "
              "network copied to every position; trained: the formation's own chain.", "",
              "Formations:", ""] + [f"- `{n}`: {why}" for n, why in reasons.items()]
    write_text(md_path, "\n".join(lines) + "\n")
