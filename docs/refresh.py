"""Refresh docs/ and the README's generated blocks from a finished pipeline run.

    python docs/refresh.py [--wall "18 min 11 s"] [--run PATH]

Copies the figures and tables shown in the README into docs/, and rewrites the blocks between
``<!-- BEGIN name -->`` and ``<!-- END name -->`` in the README and docs/*.md from results/ (so
no number there is typed by hand). ``--wall`` is the measured wall time of the run (the shell
measures it, not a file), kept from the docs if not given.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ["vehicle_calibration", "scenarios", "fig08", "scores", "fig09", "fig10", "fig12",
           "fig14", "robustness", "columns", "columns_trajectories"]


def block(readme: str, name: str, text: str) -> str:
    pattern = re.compile(f"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)
    if not pattern.search(readme):
        raise SystemExit(f"README has no block {name}")
    return pattern.sub(lambda m: m.group(1) + text.rstrip() + "\n" + m.group(2), readme)


def experts_block(run: Path) -> str:
    """Every expert replicate's chosen pairs and demonstrations, and their spread."""
    rows, seen = [], []
    for folder in sorted((run / "results/experts").glob("e*/selection.csv")):
        k = int(folder.parent.name[1:])
        sel = pd.read_csv(folder)
        trained = len(pd.read_csv(folder.parent / "train/curve.csv"))
        demos = {}
        for name in ("optimal", "suboptimal"):
            out = subprocess.run([sys.executable, "-m", "auvpaper.cli", "demos", "inspect",
                                  str(run / f"results/demos/e{k}/{name}.h5"), "--json"],
                                 capture_output=True, text=True, check=True).stdout
            demos[name] = json.loads(out)
        for name in ("optimal", "suboptimal"):
            s = sel[sel.selection == name].set_index("agent")
            d = demos[name]
            rows.append(f"| e{k} | {name} | {s.loc['leader', 'checkpoint_episode']} / "
                        f"{s.loc['follower', 'checkpoint_episode']} | "
                        f"{s.loc['leader', 'mean_return']:.1f} / "
                        f"{s.loc['follower', 'mean_return']:.1f} | "
                        f"{s.loc['leader', 'success_rate']:.2f} | "
                        f"{d['agents']['leader']['mean_return']:.1f} / "
                        f"{d['agents']['follower']['mean_return']:.1f} | "
                        f"{d['success_rate']:.2f} |")
            seen.append((name, s.loc["leader", "mean_return"], s.loc["follower", "mean_return"]))
        episodes, mode = sel.episodes.iloc[0], "greedy" if sel.greedy.iloc[0] else "sampled"
    spread = pd.DataFrame(seen, columns=["selection", "leader", "follower"]).groupby(
        "selection").agg(["min", "max"])
    lines = [f"`train_expert_*`: {trained:,} episodes per replicate. Per replicate "
             f"(`results/experts/e{{k}}/selection.csv`: joint rollouts of the chosen pair, "
             f"{episodes} episodes, actions {mode}; then the demonstration files, other "
             "episodes, `auvpaper demos inspect`):", "",
             "| replicate | selection | snapshots (leader / follower) | return L / F | success "
             "| demos: return L / F | demos: success |", "|---|---|---|---:|---:|---:|---:|",
             *rows, ""]
    for name in ("optimal", "suboptimal"):
        r = spread.loc[name]
        lines.append(f"Spread over the replicates, {name}: leader {r['leader', 'min']:.1f} to "
                     f"{r['leader', 'max']:.1f}, follower {r['follower', 'min']:.1f} to "
                     f"{r['follower', 'max']:.1f}.")
    return "\n".join(lines)


def expert_spread_block(run: Path) -> str:
    """The expert replicates' spread, as results/summary/experts.csv has it."""
    from auvpaper.eval.experts import experts_markdown

    table = pd.read_csv(run / "results/summary/experts.csv")
    n = int(table.expert_seed.notna().sum())
    return (f"Expert replicates (`results/summary/experts.csv`, {n} replicates): the optimal "
            "and sub-optimal pair of each as selected (joint rollouts of the pair, "
            "`selection.csv`), the optimal pair's evaluation (`evaluation.episodes` per task), "
            "and the mean, min, max and standard deviation over the replicates. Imitation runs "
            "are normalised by their own replicate's optimal return, IPPO by the mean:\n\n"
            + experts_markdown(table))


def training_block(run: Path) -> str:
    t = pd.read_csv(run / "results/summary/training.csv")
    seeds = t.seed.nunique()
    lines = [f"Mean over {seeds} seeds (± s.d.) of the return over the last 10 % of episodes; "
             "normalised: by the run's own expert replicate's optimal return (IPPO: by the "
             "replicates' mean); episodes until the trailing 100-episode mean reached 90 % of "
             "that expert's return:", "",
             "| method | leader final | follower final | normalised final L / F | "
             "normalised AUC L / F | leader: episodes to 90 % | follower: episodes to 90 % |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for method, g in t.groupby("method", sort=False):
        cells = []
        for agent in ("leader", "follower"):
            f = g[g.agent == agent].final_return
            cells.append(f"{f.mean():.1f} ± {f.std():.1f}")
        for column in ("normalised_final", "auc_normalised"):
            by = g.groupby("agent")[column].mean()
            cells.append(f"{by['leader']:.3f} / {by['follower']:.3f}")
        for agent in ("leader", "follower"):
            e = g[g.agent == agent].episodes_to_90pct
            cells.append(f"{e.mean():.0f} ± {e.std():.0f}" if e.notna().all() else
                         f"{e.mean():.0f} ({e.notna().sum()} of {len(e)} reached)"
                         if e.notna().any() else "never")
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("BC's episodes are its evaluation episodes (`bc.eval_episodes` after each epoch), "
                 "not training episodes.")
    return "\n".join(lines)


def claims_block(run: Path) -> str:
    c = pd.read_csv(run / "results/claims.csv")
    parts = []
    for verdict in ("supported", "not supported", "inconclusive"):
        names = ", ".join(c[c.verdict == verdict].claim) or "none"
        parts.append(f"**{verdict}**: {names}")
    stable = c[c.stable.astype(bool)]
    differ = c[~c.replicates_agree.astype(bool)]
    return ("Claims (`results/claims.md`, copy [docs/claims.md](docs/claims.md)): "
            + "; ".join(parts) + f". Stable when each expert replicate is left out in turn "
            f"(two-level intervals, docs/evaluation.md): {len(stable)} of "
            f"{len(c)} ({', '.join(stable.claim) or 'none'}); verdicts that differ between "
            f"expert replicates: {', '.join(differ.claim) or 'none'}.")


def claims_words_block(run: Path) -> str:
    """Each claim in a line: what the paper says, our verdict, and whether it is stable when
    each expert replicate is left out (results/claims.csv)."""
    c = pd.read_csv(run / "results/claims.csv")
    lines = []
    for r in c.itertuples():
        stable = "stable" if bool(r.stable) else "not stable"
        lines.append(f"- **{r.claim}** {r.statement} **{r.verdict}** ({stable} with each "
                     "expert replicate left out)")
    return "\n".join(lines)


def robustness_block(run: Path) -> str:
    """Success rate per method and sweep: nominal, mean and worst case over the values."""
    s = pd.read_csv(run / "results/robustness/summary.csv")
    s = s[s.metric == "success_rate"]
    sweeps = list(dict.fromkeys(s.sweep))
    lines = ["![robustness](robustness.png)", "",
             "Success rate over all tasks (`results/robustness/summary.csv`): nominal / mean / "
             "worst over each sweep's values (the worst's value; * = extrapolation).", "",
             "| method | " + " | ".join(sweeps) + " |", "|---|" + "---|" * len(sweeps)]
    for method, g in s.groupby("method", sort=False):
        cells = []
        for name in sweeps:
            r = g[g.sweep == name].iloc[0]
            star = "*" if r.worst_is_extrapolation else ""
            cells.append(f"{r.nominal:.2f} / {r['mean']:.2f} / {r.worst:.2f} "
                         f"({r.worst_value:g}{star})")
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    d = pd.read_csv(run / "results/robustness/degradation.csv")
    lines += ["", "Which method degrades less (`results/robustness/degradation.csv`: a seed's "
              "nominal success minus its mean over the other values; the difference of the "
              "two methods' `claims.statistic` with its 95 % bootstrap CI):", "",
              "| sweep | methods | degradation a / b | b - a [95 % CI] | verdict |",
              "|---|---|---|---|---|"]
    for r in d.itertuples():
        lines.append(f"| {r.sweep} | {r.method_a} / {r.method_b} | {r.degradation_a:.2f} / "
                     f"{r.degradation_b:.2f} | {r.difference_b_minus_a:+.2f} [{r.low:+.2f}, "
                     f"{r.high:+.2f}] | {r.verdict} |")
    return "\n".join(lines)


def columns_block(run: Path) -> str:
    """Zero-shot columns: the formation's success per column length and, in the longest, the
    tracking error per position and its slope down the column (all tasks, 95 % CIs)."""
    t = pd.read_csv(run / "results/columns/table.csv")
    t = t[t.task == "all"]
    s = pd.read_csv(run / "results/columns/slopes.csv")
    lengths = sorted(t.followers.unique())
    longest = max(lengths)
    lines = ["All tasks, mean over seeds [95 % bootstrap CI] (`results/columns/table.csv`, "
             "`slopes.csv`): the formation's success rate with n followers; in the column of "
             f"{longest}, each position's mean tracking error e_t and the slope of e_t per "
             "position (grows: yes when its CI lies above 0, no when below, else open).", "",
             "| method | " + " | ".join(f"success, n = {n}" for n in lengths)
             + f" | e_t by position (n = {longest}) | slope per position | grows |",
             "|---|" + "---:|" * len(lengths) + "---|---:|---|"]
    for method, g in t.groupby("method", sort=False):
        first = g[g.position == 1].set_index("followers")
        cells = [f"{100 * first.loc[n, 'success_rate']:.1f} % "
                 f"[{100 * first.loc[n, 'success_rate_low']:.0f}, "
                 f"{100 * first.loc[n, 'success_rate_high']:.0f}]" for n in lengths]
        errors = g[g.followers == longest].sort_values("position").mean_tracking_error
        r = s[(s.method == method) & (s.followers == longest)].iloc[0]
        lines.append(f"| {method} | " + " | ".join(cells)
                     + f" | {' / '.join(f'{e:.3f}' for e in errors)} | "
                     f"{r.slope_per_position:+.3f} [{r.low:+.3f}, {r.high:+.3f}] | "
                     f"{'yes' if r.low > 0 else 'no: it falls' if r.high < 0 else 'open'} |")
    return "\n".join(lines)


def variants_block(run: Path) -> str:
    """Which verdicts hold in every study, and IPPO's dense-closure success in each (the
    matrix and Table 3 of results/variants/)."""
    matrix = pd.read_csv(run / "results/variants/claims_matrix.csv")
    studies = [c.removesuffix("_verdict") for c in matrix.columns if c.endswith("_verdict")]
    robust = matrix[matrix.robust.astype(bool)]
    lines = [f"- Robust (the same verdict in all {len(studies)} studies): "
             f"{', '.join(robust.claim)}."]
    for r in matrix[~matrix.robust.astype(bool)].itertuples():
        verdicts = ", ".join(f"{getattr(r, f'{s}_verdict')} ({s})" for s in studies)
        lines.append(f"- Not robust: {r.claim}: {verdicts}.")
    dense = []
    for study in studies:
        folder = run / ("results" if study == "nominal" else f"results/variants/{study}/results")
        t3 = pd.read_csv(folder / "table3.csv").set_index(["task", "algorithm"])
        ippo, magail = (t3.loc[("dense_closure", a)] for a in ("IPPO", "MAGAIL"))
        dense.append(f"{study} {100 * ippo.success_rate:.1f} % "
                     f"(MAGAIL {100 * magail.success_rate:.1f} %)")
    lines.append("- Dense closure, IPPO's success (paper 43 %): " + "; ".join(dense) + ".")
    return "\n".join(lines)


def cpu_of(run: Path) -> str:
    """The CPU the run's jobs ran on (results/benchmarks_per_rule.csv)."""
    rules = pd.read_csv(run / "results/benchmarks_per_rule.csv")
    return str(rules.cpu.iloc[0]) if "cpu" in rules else "CPU not recorded"


def draws_block(run: Path) -> str:
    """Which verdicts and Table 3 cells hold in every draw (results/draws/table.csv)."""
    from auvpaper.plots.tables import draws_summary_lines

    table = pd.read_csv(run / "results/draws/table.csv")
    return "\n".join([f"On {cpu_of(run)}, the nominal study and `snakemake draws` (every seed "
                      "moved):", *draws_summary_lines(table), "",
                      "Side by side: [docs/draws.md](docs/draws.md)."])


def rulegraph(checkout: Path = ROOT) -> str:
    """The default target's rule graph as Mermaid (``snakemake --rulegraph mermaid-js`` in the
    checkout: the workflow as the code defines it, whatever has run)."""
    out = subprocess.run([sys.executable, "-m", "snakemake", "--rulegraph", "mermaid-js",
                          "--quiet", "all"], cwd=checkout, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"snakemake --rulegraph failed in {checkout}:\n{out.stderr[-2000:]}")
    return canonical_graph(out.stdout.strip())


def canonical_graph(graph: str) -> str:
    """The Mermaid graph with its edges sorted by (source, target): Snakemake writes them in a
    set's order, which changes from run to run, so an unchanged workflow would show a diff."""
    edge = re.compile(r"^\s*id(\d+) --> id(\d+)\s*$")
    lines = graph.splitlines()
    at = [i for i, line in enumerate(lines) if edge.match(line)]
    if not at:
        return graph
    edges = sorted((lines[i] for i in at),
                   key=lambda line: tuple(int(g) for g in edge.match(line).groups()))
    skip = set(at)
    rest = [line for i, line in enumerate(lines) if i > at[0] and i not in skip]
    return "\n".join(lines[:at[0]] + edges + rest)


def bench_block(run: Path, wall: str) -> str:
    rules = pd.read_csv(run / "results/benchmarks_per_rule.csv")
    lines = [f"The whole pipeline, `snakemake --cores 2` from a fresh clone on this machine "
             f"(2 cores, {cpu_of(run)}): **{wall}**. Where the time goes "
             "(`results/benchmarks_per_rule.csv`, from the rules' `benchmark:` files; two jobs "
             "run at a time):", "",
             "| rule | jobs | total wall time (s) | longest job (s) | peak memory (MB) |",
             "|---|---:|---:|---:|---:|"]
    for r in rules.itertuples():
        lines.append(f"| {r.rule} | {r.jobs} | {r.total_wall_s:.0f} | {r.max_wall_s:.0f} | "
                     f"{r.peak_rss_mb:.0f} |")
    return "\n".join(lines)


def _commit(checkout: Path) -> str:
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=checkout,
                         capture_output=True, text=True)
    return out.stdout.strip() or "unknown commit"


def numerics_block(before: Path, run: Path) -> str:
    """Two runs of the default study compared (an earlier commit ``before``, the same machine
    kind): each claim's verdict, each Table 3 cell and each rule's job time."""
    lines = [f"The run of commit {_commit(before)} (before) and that of commit {_commit(run)} "
             f"(after), both on {cpu_of(run)}:", "",
             "| claim | verdict before | verdict after | moved |", "|---|---|---|---|"]
    claims = pd.read_csv(before / "results/claims.csv").merge(
        pd.read_csv(run / "results/claims.csv"), on="claim", suffixes=("_b", "_a"))
    for r in claims.itertuples():
        moved = "**yes**" if r.verdict_b != r.verdict_a else "no"
        lines.append(f"| {r.claim} | {r.verdict_b} | {r.verdict_a} | {moved} |")
    lines += ["", "| task | method | success before | success after |", "|---|---|---:|---:|"]
    table = pd.read_csv(before / "results/table3.csv").merge(
        pd.read_csv(run / "results/table3.csv"), on=["task", "method"], suffixes=("_b", "_a"))

    def cell(r, side: str) -> str:
        rate, low, high = (100 * getattr(r, f"success_rate{k}_{side}") for k in ("", "_low",
                                                                                  "_high"))
        return f"{rate:.1f} % [{low:.1f}, {high:.1f}]"
    for r in table.itertuples():
        lines.append(f"| {r.task} | {r.method} | {cell(r, 'b')} | {cell(r, 'a')} |")
    lines += ["", "| rule | jobs | job time before (s) | after (s) | after / before |",
              "|---|---:|---:|---:|---:|"]
    rules = pd.read_csv(before / "results/benchmarks_per_rule.csv").merge(
        pd.read_csv(run / "results/benchmarks_per_rule.csv"), on="rule", suffixes=("_b", "_a"))
    for r in rules.itertuples():
        lines.append(f"| {r.rule} | {r.jobs_a} | {r.total_wall_s_b:.0f} | {r.total_wall_s_a:.0f} "
                     f"| {r.total_wall_s_a / r.total_wall_s_b:.2f} |")
    lines.append(f"| all benchmarked jobs | | {rules.total_wall_s_b.sum():.0f} | "
                 f"{rules.total_wall_s_a.sum():.0f} | "
                 f"{rules.total_wall_s_a.sum() / rules.total_wall_s_b.sum():.2f} |")
    return "\n".join(lines)


def copied_block(run: Path, table: str) -> str:
    """A generated table of the run (``table``, relative to it), headed by the run's CPU."""
    return f"On {cpu_of(run)} (`{table}`):\n\n" + (run / table).read_text()


def refresh(run: Path, root: Path = ROOT, wall: str | None = None,
            before: Path | None = None) -> None:
    """Copy run's figures and tables into root/docs and rewrite every generated block of
    root/README.md and root/docs/*.md from run's results (``wall``: kept from the docs if None;
    ``before``: an earlier commit's run to compare with, the ``numerics`` block)."""
    docs = root / "docs"
    for name in FIGURES:
        shutil.copy(run / "figures" / f"{name}.png", docs / f"{name}.png")
    for name in ("table3", "claims"):
        shutil.copy(run / "results" / f"{name}.md", docs / f"{name}.md")
    variants = (run / "results/variants/claims_matrix.csv").exists()  # `snakemake variants` ran
    if variants:
        for name in ("claims_matrix.md", "table3.md"):
            shutil.copy(run / "results/variants" / name, docs / "variants" / name)
        shutil.copy(run / "figures/variants/claims_matrix.png", docs / "variants/claims_matrix.png")
    draws = (run / "results/draws/table.csv").exists()  # `snakemake draws` ran
    if draws:
        shutil.copy(run / "results/draws/table.md", docs / "draws.md")
    mechanism = (run / "results/mechanism/table.md").exists()  # `snakemake mechanism` ran
    if mechanism:
        for name in ("mechanism", "mechanism_seeds"):
            shutil.copy(run / "figures" / f"{name}.png", docs / f"{name}.png")
    pages = {path: path.read_text() for path in [root / "README.md", *sorted(docs.glob("*.md"))]}
    if wall is None:
        m = re.search(r"this machine \(2 cores, [^)]*\): \*\*(.+?)\*\*",
                      "\n".join(pages.values()))
        wall = m.group(1) if m else "not measured"
    blocks = {"table3": (run / "results/table3.md").read_text(), "experts": experts_block(run),
              "expert_spread": expert_spread_block(run), "training": training_block(run),
              "claims": claims_block(run), "claims_words": claims_words_block(run),
              "robustness": robustness_block(run),
              "columns": columns_block(run),
              "bench": bench_block(run, wall),
              "layouts": copied_block(run, "results/layouts/answer.md")}
    graph = rulegraph()
    (docs / "rulegraph.mmd").write_text(graph + "\n")
    blocks["rulegraph"] = f"```mermaid\n{graph}\n```"
    if before is not None:
        blocks["numerics"] = numerics_block(before, run)
    if variants:
        blocks["variants"] = variants_block(run)
    if draws:
        blocks["draws"] = draws_block(run)
    if mechanism:
        blocks["mechanism"] = copied_block(run, "results/mechanism/table.md")
        blocks["mechanism_claims"] = copied_block(run, "results/mechanism/claims_matrix.md")
        blocks["mechanism_paper_sized"] = copied_block(
            run, "results/mechanism/more_seeds/paper_sized.md")
    for name, text in blocks.items():  # each block lives in one page: the README or a docs page
        holders = [path for path, page in pages.items() if f"<!-- BEGIN {name} -->" in page]
        if len(holders) != 1:
            raise SystemExit(f"block {name} is in {len(holders)} pages, not one")
        pages[holders[0]] = block(pages[holders[0]], name, text)
    for path, page in pages.items():
        path.write_text(page)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall", help='measured wall time of the run, e.g. "18 min 11 s"')
    ap.add_argument("--run", type=Path, default=ROOT,
                    help="the folder the pipeline ran in (a fresh clone; default: here)")
    ap.add_argument("--before", type=Path,
                    help="an earlier commit's run on the same machine kind: the numerics block")
    args = ap.parse_args()
    refresh(args.run.resolve(), ROOT, args.wall,
            None if args.before is None else args.before.resolve())


if __name__ == "__main__":
    main()
