"""The study's tables as markdown (and CSV) files, beside its figures: Table 3 (success rates of
the final policies on the three tasks with their CIs, :mod:`auvpaper.eval.table3`, beside the
paper's), the claims table (:mod:`auvpaper.eval.verdicts`), the verdict matrices of variants and
mechanism levels, the formations' and draws' comparisons and the methods table."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd

from auvpaper.config import Roles, Thresholds  # config keys roles, claims
from auvpaper.eval.draws import summary as draws_summary
from auvpaper.eval.expert_summary import experts_markdown
from auvpaper.eval.stats import Bootstrap
from auvpaper.eval.table3 import PAPER_ALGORITHMS, PAPER_TABLE3, paper_rate, success_cell
from auvpaper.io import write_text
from auvpaper.pipeline.study import eval_dir, expert_dir
from auvpaper.plots.style import method_label

TABLE3_COLUMNS = ["task", "algorithm", "method", "success_rate", "success_rate_low",
                  "success_rate_high", "episodes", "paper_success_rate", "success_rate_min",
                  "success_rate_max", "seeds", "greedy"]
__all__ = ["PAPER_TABLE3", "TABLE3_COLUMNS", "claims_markdown", "draws_summary_lines",
           "formations_markdown", "table3", "write_draws", "write_matrix", "write_methods_table",
           "write_table3",
           "write_table3_studies"]


def table3(evaluation: pd.DataFrame, tasks: list[str], roles: Roles,
           settings: Bootstrap, plugins: tuple[str, ...] = ()) -> pd.DataFrame:
    """One row per (task, paper algorithm): the success rate over seeds with its CI; then one
    per plug-in method (``plugins``, auvpaper.rl.methods), named as in ``methods``."""
    rows = []
    columns = [(role, name, getattr(roles, role)) for role, name in PAPER_ALGORITHMS.items()]
    columns += [(None, m, m) for m in plugins]
    for task in tasks:
        for role, name, method in columns:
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
                 "Rate: mean over seeds; CI: 95 %, over the study's units (the expert "
                 "replicates for a method that learns from an expert, the seeds for IPPO) with "
                 "the episodes' "
                 "binomial noise (docs/evaluation.md). Paper: Fang et al. (2022), Table 3.")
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
    lines += ["", "Success rate, mean over seeds (95 % CI over the expert replicates for "
              "MAGAIL, over seeds for IPPO) of each study's final policies; the studies' seeds "
              "differ (see their table3.csv)."]
    write_text(md_path, "\n".join(lines) + "\n")


def write_matrix(matrix: pd.DataFrame, reasons: dict[str, str], csv_path: str | os.PathLike,
                 md_path: str | os.PathLike, differences: pd.DataFrame | None = None) -> None:
    """The verdict matrix (auvpaper.eval.matrix) as CSV and markdown; ``reasons``: each study
    (nominal first) and why it exists; ``differences``: each variant's success rates against
    the nominal study's (``success_differences``), a table of their own in the markdown."""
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
    lines += ["", "What each study could resolve: the minimum detectable effect at 80 % power of "
              "each open part (about 2.8 standard errors; empty where every part was decided).",
              "",
              "| claim | " + " | ".join(studies) + " |", "|---|" + "---|" * len(studies)]
    for _, r in matrix.iterrows():
        lines.append(f"| {r.claim} | "
                     + " | ".join(str(r[f"{s}_mde_80"]).replace("|", "\\|") for s in studies)
                     + " |")
    if differences is not None and len(differences):
        lines += ["", "Success rates against the nominal study: variant - nominal, mean over "
                  "the runs, 95 % CI paired by seed (each seed's runs share seed and expert "
                  "replicate across the studies).", "",
                  "| study | task | method | nominal | variant | difference [95 % CI] | moved |",
                  "|---|---|---|---:|---:|---|---|"]
        for r in differences.itertuples():
            lines.append(f"| {r.study} | {r.task} | {r.method} | {100 * r.nominal:.1f} % | "
                         f"{100 * r.variant:.1f} % | {100 * r.difference:+.1f} "
                         f"[{100 * r.low:+.1f}, {100 * r.high:+.1f}] | {r.moved} |")
    lines += ["", "Studies:", ""] + [f"- `{s}`: {why}" for s, why in reasons.items()]
    write_text(md_path, "\n".join(lines) + "\n")


def _agree(flag) -> str:
    """yes / **no** / n/a (no replicate holds more than one run)."""
    if flag is None or (isinstance(flag, float) and np.isnan(flag)):
        return "n/a"
    return "yes" if bool(flag) else "**no**"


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
    subsets = table.replication.iloc[0] if len(table) else ""
    lines += ["", f"Replication check: seeds {seeds}; each claim judged again on: {subsets}.",
              "", "| claim | verdict | replication subsets | stable | per expert replicate "
              "(first part's estimate, verdict) | replicates agree | minimum detectable effect "
              "at 80 % power (open parts) |", "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.claim} | {r.verdict} | {cell(r.verdicts_replication)} | "
                     f"{'yes' if r.stable else '**no**'} | "
                     f"{cell(r.replicates) or 'one seed per expert'} | "
                     f"{_agree(r.replicates_agree)} | "
                     f"{cell(r.mde_80)} |")
    b = thresholds.bootstrap
    alpha = 1 - b.confidence
    lines += ["", f"Verdict rule: each part of a claim has a {100 * b.confidence:.0f} % CI of "
              f"the {thresholds.statistic} (Table 3 cells: the mean): a t-interval on the "
              "study's independent units (the expert replicates for MAGAIL and BC, the seeds for "
              "IPPO; the IQM: Tukey-McLaughlin's), success rates a Wilson interval at the "
              "design's effective number of episodes, a comparison of methods that ran the same "
              "seeds paired by seed (docs/evaluation.md, \"Intervals\"). A part holds when "
              f"that CI lies on the claim's side ('comparable': its {100 * (1 - 2 * alpha):.0f} "
              "% CI inside the margin, two one-sided tests), is contradicted when its CI at "
              f"1 - {alpha:g} / m (Bonferroni over the claim's m parts) lies wholly on the "
              "other side; a claim is supported when every part holds, not supported when some "
              "part is contradicted, inconclusive otherwise. Stable: no replication subset "
              "(the study without one expert replicate; with one replicate, a half of the "
              "seeds) has a CI or a point estimate on the other side from the whole's estimate. "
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
                  "by its own replicate's optimal return, IPPO seed s by replicate s % K's.", "",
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
    lines += ["", "All evaluation tasks; mean over seeds (95 % CI over the study's units). "
              "Zero-shot: the one-follower policies of the nominal study with the follower "
              "network copied to every position; trained: the formation's own chain.", "",
              "Formations:", ""] + [f"- `{n}`: {why}" for n, why in reasons.items()]
    write_text(md_path, "\n".join(lines) + "\n")


def draws_summary_lines(table: pd.DataFrame) -> list[str]:
    """What holds in every draw and what does not (``auvpaper.eval.draws.summary``), as
    markdown bullets: the end of results/draws/table.md and the README's draws block."""
    s = draws_summary(table)

    def listed(items) -> str:
        return ", ".join(items) or "none"

    return [f"- Verdicts the same in every draw: {listed(s['claims_same_verdict'])}.",
            f"- Verdicts that moved: {listed(s['claims_verdict_moved'])}; supported in one "
            f"draw and not supported in another: {listed(s['claims_contradicted'])}.",
            f"- Table 3 cells with disjoint CIs: {listed(s['cells_disjoint'])}; with a point "
            f"outside another draw's CI: {listed(s['cells_point_outside'])}."]


def write_draws(table: pd.DataFrame, seeds: dict[str, str], cpu: str,
                csv_path: str | os.PathLike, md_path: str | os.PathLike) -> None:
    """The draws side by side (``auvpaper.eval.draws``) as CSV and markdown; ``seeds``: each
    draw (nominal first) and the run seeds it trained; ``cpu``: the machine's CPU."""
    names = list(seeds)
    write_text(csv_path, table.to_csv(index=False, float_format="%.6g"))

    def interval(r, name, percent: bool) -> str:
        f = (lambda x: f"{100 * x:.1f}") if percent else (lambda x: f"{x:+.3g}")
        ci = "" if pd.isna(r[f"{name}_low"]) else f" [{f(r[f'{name}_low'])}, " \
                                                   f"{f(r[f'{name}_high'])}]"
        return f"{f(r[f'{name}_point'])}{ci}"

    def yes(flag) -> str:
        return "yes" if bool(flag) else "**no**"

    cells, claims = table[table.kind == "table3"], table[table.kind == "claim"]
    lines = [f"Draws of the study on {cpu}: "
             + "; ".join(f"`{n}` (seeds {s})" for n, s in seeds.items()) + ".", "",
             "Table 3, success rate in % (95 % CI: two-level for MAGAIL, over seeds for IPPO):",
             "", "| cell | " + " | ".join(names) + " | points inside the other's CI | "
             "CIs overlap |", "|---|" + "---:|" * len(names) + "---|---|"]
    for _, r in cells.iterrows():
        lines.append(f"| {r['item']} | " + " | ".join(interval(r, n, True) for n in names)
                     + f" | {yes(r.points_inside)} | {yes(r.overlap)} |")
    lines += ["", "Claims: verdict and key part (its first part, all runs) with its 95 % CI:", "",
              "| claim | " + " | ".join(names) + " | same verdict | points inside the other's "
              "CI |", "|---|" + "---|" * len(names) + "---|---|"]
    for _, r in claims.iterrows():
        lines.append(f"| {r['item']} | " + " | ".join(
            f"**{r[f'{n}_verdict']}** {interval(r, n, False)}" for n in names)
            + f" | {yes(r.same_verdict)} | {yes(r.points_inside)} |")
    lines += ["", *draws_summary_lines(table)]
    write_text(md_path, "\n".join(lines) + "\n")


def write_methods_table(table: pd.DataFrame, new: list[str], agents: tuple[str, ...],
                        tasks: list[str], csv_path: str | os.PathLike,
                        md_path: str | os.PathLike) -> None:
    """The table as CSV and Markdown; the methods in ``new`` (beyond the paper's) marked."""
    write_text(csv_path, table.to_csv(index=False, float_format="%.4g"))

    def cell(r: dict, key: str, scale: float, digits: int) -> str:
        low, high = r[f"{key}_low"], r[f"{key}_high"]
        ci = "" if pd.isna(low) else f" ({scale * low:.{digits}f}-{scale * high:.{digits}f})"
        return f"{scale * r[key]:.{digits}f}{ci}"

    head = ([f"normalised return, {a}" for a in agents]
            + [f"success %, {t}" for t in tasks] + ["seeds"])
    lines = ["| method | " + " | ".join(head) + " |", "|---|" + "---:|" * len(head)]
    for r in table.to_dict("records"):
        name = method_label(r["method"]) + (" (beyond the paper)" if r["method"] in new else "")
        cells = ([cell(r, f"normalised_{a}", 1.0, 2) for a in agents]
                 + [cell(r, f"success_{t}", 100.0, 1) for t in tasks] + [str(r["seeds"])])
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "Means over seeds with 95 % t-intervals (over the expert "
              "replicates for a method that learns from an expert, over "
              "seeds otherwise); normalised return: the final return over the expert's, per "
              "agent (the scores figure); success: final policies on each evaluation task, as "
              "in Table 3."]
    write_text(md_path, "\n".join(lines) + "\n")
