"""The generated blocks of README.md and docs/: each a function of a finished run's folder,
registered with the Snakemake target whose outputs it reads (``@block``), so that rule
``doc_block`` (workflow/rules/docs.smk) writes each as ``results/docs/{name}.md`` and
``snakemake docs`` writes them into the pages (``auvpaper.docs.pages``). No number in a block
is typed by hand."""

from __future__ import annotations

import functools
import re
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from auvpaper.data.commits import recorded_commit

WORKFLOW = "workflow"  # a block of the workflow itself (its rules), read from no run


@dataclass(frozen=True)
class Block:
    """A generated block: its marker's name, the target whose outputs it reads ("all": the
    default run; ``WORKFLOW``: none), the targets it reads too when they ran, the other run it
    compares with (a ``docs`` config key, None: this run only) and its builder (the run's
    folder, and the other run's with ``compare``; None: the block keeps what it shows)."""

    name: str
    target: str
    build: Callable[..., str | None]
    also: tuple[str, ...] = ()
    compare: str | None = None


BLOCKS: dict[str, Block] = {}


def block(name: str, target: str = "all", also: tuple[str, ...] = (),
          compare: str | None = None):
    """Register the decorated builder as the generated block ``name`` (``Block``)."""
    def register(build):
        if name in BLOCKS:
            raise ValueError(f"generated block {name!r} registered twice")
        BLOCKS[name] = Block(name, target, build, tuple(also), compare)
        return build
    return register


def build(name: str, run: Path, other: Path | None = None) -> str | None:
    """Block ``name``'s text from the run in folder ``run`` (``other``: the compared run)."""
    b = BLOCKS[name]
    return b.build(run, other) if b.compare else b.build(run)


@functools.cache
def _inspect(path: Path) -> dict:
    """A demonstration file's summary (``auvpaper demos inspect``), read once per process."""
    from auvpaper.data.demos import inspect

    return inspect(path)


@block("experts")
def experts_block(run: Path) -> str:
    """Every expert replicate's chosen pairs and demonstrations, and their spread."""
    rows, seen = [], []
    for folder in sorted((run / "results/experts").glob("e*/selection.csv")):
        k = int(folder.parent.name[1:])
        sel = pd.read_csv(folder)
        trained = len(pd.read_csv(folder.parent / "train/curve.csv"))
        demos = {name: _inspect(run / f"results/demos/e{k}/{name}.h5")
                 for name in ("optimal", "suboptimal")}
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


@block("expert_spread")
def expert_spread_block(run: Path) -> str:
    """The expert replicates' spread, as results/summary/experts.csv has it."""
    from auvpaper.eval.expert_summary import experts_markdown

    table = pd.read_csv(run / "results/summary/experts.csv")
    n = int(table.expert_seed.notna().sum())
    return (f"Expert replicates (`results/summary/experts.csv`, {n} replicates): the optimal "
            "and sub-optimal pair of each as selected (joint rollouts of the pair, "
            "`selection.csv`), the optimal pair's evaluation (`evaluation.episodes` per task), "
            "and the mean, min, max and standard deviation over the replicates. Imitation runs "
            "are normalised by their own replicate's optimal return, IPPO seed s by "
            "replicate s % K's:\n\n"
            + experts_markdown(table))


@block("training")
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


@block("lengths")
def lengths_block(run: Path) -> str:
    """MAGAIL's episode lengths at the end of training beside the optimal demonstrations'
    (does an agent linger where the discriminator pays it for staying?)."""
    from auvpaper.config import kind_of, load_config
    from auvpaper.eval.summary import FINAL_FRACTION, final_mean

    adversarial = {m for m, spec in load_config().methods.items()  # MAGAIL's: PPO on demos
                   if kind_of(spec.kind).ppo and kind_of(spec.kind).imitation}
    lines = []
    for folder in sorted(p for p in (run / "results/runs").iterdir() if p.name in adversarial):
        per_run = [final_mean(pd.read_csv(c).length) for c in folder.glob("seed*/curve.csv")]
        lines.append(f"{folder.name} {min(per_run):.0f}-{max(per_run):.0f}")
    demos = [f"{d['steps'] / d['episodes']:.0f}" for d in map(
        _inspect, sorted((run / "results/demos").glob("e*/optimal.h5")))]
    return (f"Episode length in steps, the mean over the last {100 * FINAL_FRACTION:.0f} % of "
            "training per run, lowest to highest run (`results/runs/*/seed*/curve.csv`): "
            + "; ".join(lines) + ". The optimal demonstrations' mean, per expert replicate: "
            + ", ".join(demos) + ".")


@block("claims")
def claims_block(run: Path) -> str:
    c = pd.read_csv(run / "results/claims.csv")
    parts = []
    for verdict in ("supported", "not supported", "inconclusive"):
        names = ", ".join(c[c.verdict == verdict].claim) or "none"
        parts.append(f"**{verdict}**: {names}")
    stable = c[c.stable.astype(bool)]
    agree = c.replicates_agree.dropna()
    differ = c.loc[agree.index[~agree.astype(bool)]]
    return ("Claims (`results/claims.md`, copy "
            "[docs/run/results/claims.md](docs/run/results/claims.md)): "
            + "; ".join(parts) + f". Stable when each expert replicate is left out in turn "
            f"(intervals over the units, docs/evaluation.md): {len(stable)} of "
            f"{len(c)} ({', '.join(stable.claim) or 'none'})"
            + (f"; verdicts that differ between expert replicates: "
               f"{', '.join(differ.claim) or 'none'}." if len(agree) else
               " (one seed per expert: no replicate alone to judge)."))


@block("claims_words", also=('draws',))
def claims_words_block(run: Path) -> str:
    """Each claim in a line: what the paper says, our verdict; with a second draw whether it is
    decided in both (the same decided verdict) or not decided at this size, and for an open
    claim its parts' minimum detectable effects (results/claims.csv, results/draws/table.csv)."""
    c = pd.read_csv(run / "results/claims.csv")
    table = run / "results/draws/table.csv"  # the draws target's, when it ran
    draws = (pd.read_csv(table).query("kind == 'claim'").set_index("item")
             if table.exists() else None)
    lines = []
    for r in c.itertuples():
        text = f"- **{r.claim}** {r.statement} **{r.verdict}**"
        notes = []
        if draws is not None and r.claim in draws.index:
            d = draws.loc[r.claim]
            others = [str(d[col]) for col in draws.columns if col.endswith("_verdict")
                      and col not in ("nominal_verdict", "same_verdict")]
            if bool(d.same_verdict) and r.verdict != "inconclusive":
                notes.append("decided in both draws")
            elif bool(d.same_verdict):
                notes.append("inconclusive in both draws")
            else:
                notes.append(f"not decided at this size: {', '.join(others)} in the second "
                             "draw")
        if r.verdict == "inconclusive" and isinstance(r.mde_80, str) and r.mde_80:
            notes.append(f"minimum detectable effect at 80 % power: {r.mde_80}")
        lines.append(text + (f" ({'; '.join(notes)})" if notes else ""))
    return "\n".join(lines)


@block("robustness")
def robustness_block(run: Path) -> str:
    """Success rate per method and sweep: nominal, mean and worst case over the values."""
    s = pd.read_csv(run / "results/robustness/summary.csv")
    s = s[s.metric == "success_rate"]
    sweeps = list(dict.fromkeys(s.sweep))
    lines = ["![robustness](run/figures/robustness.png)", "",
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
              "two methods' `claims.statistic` with its 95 % CI, paired by seed):", "",
              "| sweep | methods | degradation a / b | b - a [95 % CI] | verdict |",
              "|---|---|---|---|---|"]
    for r in d.itertuples():
        lines.append(f"| {r.sweep} | {r.method_a} / {r.method_b} | {r.degradation_a:.2f} / "
                     f"{r.degradation_b:.2f} | {r.difference_b_minus_a:+.2f} [{r.low:+.2f}, "
                     f"{r.high:+.2f}] | {r.verdict} |")
    return "\n".join(lines)


@block("columns")
def columns_block(run: Path) -> str:
    """Zero-shot columns: the formation's success per column length and, in the longest, the
    tracking error per position and its slope down the column (all tasks, 95 % CIs)."""
    t = pd.read_csv(run / "results/columns/table.csv")
    t = t[t.task == "all"]
    s = pd.read_csv(run / "results/columns/slopes.csv")
    lengths = sorted(t.followers.unique())
    longest = max(lengths)
    lines = ["All tasks, mean over seeds [95 % CI] (`results/columns/table.csv`, "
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


def _studies(run: Path) -> tuple[pd.DataFrame, list[str]]:
    """The variants' claims matrix and its studies, nominal first."""
    matrix = pd.read_csv(run / "results/variants/claims_matrix.csv")
    return matrix, [c.removesuffix("_verdict") for c in matrix.columns if c.endswith("_verdict")]


def _results(run: Path, study: str) -> Path:
    """A study's results folder in the run: the nominal one, or a variant's."""
    return run / ("results" if study == "nominal" else f"results/variants/{study}/results")


def _table3(run: Path, study: str) -> pd.DataFrame:
    return pd.read_csv(_results(run, study) / "table3.csv").set_index(["task", "algorithm"])


def _dense_closure(run: Path, studies: list[str]) -> str:
    """IPPO's and MAGAIL's dense-closure success in each study, after the paper's."""
    paper = _table3(run, "nominal").loc[("dense_closure", "IPPO"), "paper_success_rate"]
    cells = []
    for study in studies:
        ippo, magail = (_table3(run, study).loc[("dense_closure", a)] for a in ("IPPO", "MAGAIL"))
        cells.append(f"{study} {100 * ippo.success_rate:.1f} % "
                     f"(MAGAIL {100 * magail.success_rate:.1f} %)")
    return f"Dense closure, IPPO's success (paper {100 * paper:.0f} %): " + "; ".join(cells) + "."


def _size(folder: Path) -> str:
    total = sum(f.stat().st_size for f in folder.rglob("*") if f.is_file())
    return f"{total / 1e9:.1f} GB" if total >= 1e9 else f"{total / 1e6:.0f} MB"


@block("variants", "variants")
def variants_block(run: Path) -> str:
    """The variants' run (CPU, commit, wall time from its Snakemake log, disk), which verdicts
    hold in every study, and the dense closure in each (the matrix and Table 3 of
    results/variants/)."""
    matrix, studies = _studies(run)
    wall = _wall(run, "variants")
    lines = [f"`snakemake --cores 2 variants` after the default run, on {cpu_of(run)}, commit "
             f"{recorded_commit(run / 'results/variants')}: **{wall}**, "
             f"{_size(run / 'results/variants')} under "
             f"`results/variants/`; {len(studies) - 1} variants beside the nominal study.", ""]
    robust = matrix[matrix.robust.astype(bool)]
    for verdict, words in (("supported", "as the paper says"),
                           ("not supported", "against the paper"), ("inconclusive", "open")):
        claims = robust[robust.nominal_verdict == verdict].claim
        lines.append(f"- {verdict.capitalize()} in all {len(studies)} studies ({words}): "
                     f"{', '.join(claims) or 'none'}.")
    for r in matrix[~matrix.robust.astype(bool)].itertuples():
        verdicts = ", ".join(f"{getattr(r, f'{s}_verdict')} ({s})" for s in studies)
        lines.append(f"- Not robust: {r.claim}: {verdicts}.")
    lines.append(f"- {_dense_closure(run, studies)}")
    lines.append(f"- {_turning(run, studies)}")
    return "\n".join(lines)


def _turning(run: Path, studies: list[str], rotor: float = -300.0) -> str:
    """Each study's vehicle's turning radius, left turns at ``rotor`` (its calibration)."""
    cells = []
    for study in studies:
        cal = pd.read_csv(_results(run, study) / "calibration/vehicle.csv")
        turns = cal[(cal.direction == "left") & (cal.rotor == rotor)].sort_values("rudder")
        cells.append(f"{study} " + " / ".join(f"{r:.2f}" for r in turns.radius_m) + " m")
    rudders = " / ".join(f"{r:g}" for r in turns.rudder)
    return (f"Turning radius at rudder {rudders} rad, rotor {rotor:.0f} rad/s (each study's "
            "`calibration/vehicle.csv`): " + "; ".join(cells) + ".")


@block("six_dof", "six_dof")
def six_dof_block(run: Path) -> str | None:
    """The 6-DOF study against the nominal one: which verdicts moved, and the dense closure of
    both, from each study's own claims and Table 3 (``snakemake six_dof``, no matrix of all
    variants needed; None when the 6-DOF study did not run)."""
    variant = "six_dof"
    path = _results(run, variant) / "claims.csv"
    if not path.exists():
        return None
    verdicts = pd.read_csv(_results(run, "nominal") / "claims.csv")[["claim", "verdict"]].merge(
        pd.read_csv(path)[["claim", "verdict"]], on="claim", suffixes=("_nominal", "_variant"))
    moved = verdicts[verdicts.verdict_nominal != verdicts.verdict_variant]
    lines = [f"`results/variants/{variant}/results/claims.csv` against `results/claims.csv`: "
             f"**{len(verdicts) - len(moved)} of {len(verdicts)} verdicts are the nominal "
             "study's**."]
    lines += [f"- {r.claim} moved: {r.verdict_nominal} (nominal) → {r.verdict_variant} "
              f"({variant})." for r in moved.itertuples()]
    lines.append(f"- {_dense_closure(run, ['nominal', variant])}")
    return "\n".join(lines)


@block("six_dof_checks", "six_dof")
def six_dof_checks_block(run: Path) -> str | None:
    """The two vehicle models' calibration manoeuvres side by side (results/calibration/
    six_dof.csv, rule vehicle_models; None when it did not run)."""
    path = run / "results/calibration/six_dof.csv"
    if not path.exists():
        return None
    lines = ["| manoeuvre | speed planar / 6-DOF (m/s) | radius planar / 6-DOF (m) | depth "
             "excursion (m) | max roll (deg) | max pitch (deg) |",
             "|---|---|---|---:|---:|---:|"]
    table = pd.read_csv(path)
    for r in table.itertuples():
        name = "straight" if r.rudder == 0 else f"rudder {r.rudder:.3g} rad"
        radius = ("" if r.rudder == 0
                  else f"{r.radius_m_planar:.3f} / {r.radius_m_six_dof:.3f}")
        lines.append(f"| {name} | {r.speed_planar:.3f} / {r.speed_six_dof:.3f} | {radius} | "
                     f"{r.depth_excursion_m:.3f} | {r.max_roll_deg:.2f} | "
                     f"{r.max_pitch_deg:.2f} |")
    return (f"`results/calibration/six_dof.csv`, rotor {table.rotor.iloc[0]:.0f} rad/s:\n\n"
            + "\n".join(lines))


@block("formations", "formations")
def formations_block(run: Path) -> str | None:
    """Each trained formation (``snakemake formations``): its expert's optimal returns, each
    method's normalised final return per agent, the dense closure and what training in the
    column changed against the copied follower (None when the target did not run)."""
    path = run / "results/formations/comparison.csv"
    if not path.exists():
        return None
    from auvpaper.plots.markdown import method_label

    comparison = pd.read_csv(path)
    lines = ["`results/formations/`:", ""]
    for name, comp in comparison.groupby("formation", sort=False):
        res = run / "results/formations" / name / "results"
        experts = pd.read_csv(res / "summary/experts.csv")
        agents = [c.removeprefix("optimal_return_") for c in experts.columns
                  if c.startswith("optimal_return_")]
        returns = " / ".join(f"{experts[f'optimal_return_{a}'].mean():.0f}" for a in agents)
        lines.append(f"- **{name}**: the expert's optimal snapshots return {returns} "
                     f"({' / '.join(agents)}), success "
                     f"{100 * experts.optimal_success_rate.mean():.0f} % in selection.")
        train = pd.read_csv(res / "summary/training.csv")
        score = train.groupby(["method", "agent"]).normalised_final.agg(["mean", "std"])
        for method in dict.fromkeys(train.method):
            cells = " / ".join(f"{score.loc[(method, a), 'mean']:.3f}" for a in agents)
            spread = score.loc[method, "std"].max()
            lines.append(f"  - {method_label(method)}: normalised final return {cells} (seed "
                         f"sd ≤ {spread:.3f}).")
        t3 = pd.read_csv(res / "table3.csv").set_index(["task", "algorithm"])
        dense = "; ".join(f"{a} {_success(t3.loc[('dense_closure', a)])}"
                          for a in ("MAGAIL", "IPPO"))
        lines.append(f"  - Dense closure: {dense}.")
        for method, rows in comp.groupby("method", sort=False):
            said = ", ".join(f"{'success' if r.quantity == 'success_rate' else f'e_t {r.position}'}"
                             f" {r.verdict}" for r in rows.itertuples())
            lines.append(f"  - Trained in the column against the copied follower, "
                         f"{method_label(method)}: {said}.")
    return "\n".join(lines)


@block("methods", "methods")
def methods_block(run: Path) -> str:
    """The methods table of ``snakemake methods``, then each method's normalised area under
    its learning curve (results/methods/results/summary/training.csv)."""
    train = pd.read_csv(run / "results/methods/results/summary/training.csv")
    auc = train.groupby(["method", "agent"]).auc_normalised.mean()
    cells = "; ".join(f"{m} {auc.loc[(m, 'leader')]:.2f} / {auc.loc[(m, 'follower')]:.2f}"
                      for m in dict.fromkeys(train.method))
    return (copied_block(run, "results/methods/methods.md").rstrip() + "\n\nArea under the "
            "learning curve over the expert's, leader / follower (mean over seeds; BC's curve "
            f"is evaluation episodes, not comparable): {cells}.")


def cpu_of(run: Path) -> str:
    """The CPU the run's jobs ran on (results/benchmarks_per_rule.csv), else the one the bench
    target's newest JSON names (``auvpaper bench`` records it)."""
    path = run / "results/benchmarks_per_rule.csv"
    rules = pd.read_csv(path) if path.exists() else pd.DataFrame()
    if "cpu" in rules:
        return str(rules.cpu.iloc[0])
    for bench in sorted((run / BENCH).glob("*.json"), key=lambda p: -p.stat().st_mtime):
        rows = _bench(run, bench.stem)
        cpu = (rows[0] if isinstance(rows, list) and rows else rows).get("cpu")
        if isinstance(cpu, str):
            return cpu
    return "CPU not recorded"


@block("draws", "draws")
def draws_block(run: Path) -> str:
    """Which verdicts and Table 3 cells hold in every draw (results/draws/table.csv)."""
    from auvpaper.plots.markdown import draws_summary_lines

    table = pd.read_csv(run / "results/draws/table.csv")
    return "\n".join(["The nominal study and `snakemake draws` (every seed "
                      "moved):", *draws_summary_lines(table), "",
                      "Side by side: "
                      "[docs/run/results/draws/table.md](docs/run/results/draws/table.md)."])


@block("rulegraph", WORKFLOW)
def rulegraph_block(checkout: Path) -> str:
    """The default target's rule graph, a Mermaid chart (docs/rulegraph.mmd is its copy)."""
    return f"```mermaid\n{rulegraph(checkout)}\n```"


@block("outputs", WORKFLOW)
def outputs_block(checkout: Path) -> str:
    """The outputs index: each rule's path patterns and what they hold (docs/outputs.md)."""
    from auvpaper.config import load_config
    from auvpaper.pipeline.outputs import outputs_markdown

    return outputs_markdown(checkout, load_config().methods)


def rulegraph(checkout: Path) -> str:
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


def _wall(run: Path, target: str) -> str:
    """The wall time of the run's last complete run of ``target``, from its Snakemake log."""
    from auvpaper.pipeline.schedule import run_wall

    try:
        return run_wall(run, target)
    except (FileNotFoundError, ValueError):
        return "not measured (no complete Snakemake log of it)"


@block("bench")
def bench_block(run: Path) -> str:
    """The default run's wall time (its log) and each rule's job time, CPU time and memory."""
    wall = f"{_wall(run, 'all')} (`snakemake` alone, from its log)"
    rules = pd.read_csv(run / "results/benchmarks_per_rule.csv")
    lines = [f"The whole pipeline, `snakemake --cores 2` from a fresh clone on this machine "
             f"(2 cores, {cpu_of(run)}): **{wall}**. Where the time goes "
             "(`results/benchmarks_per_rule.csv`, from the rules' `benchmark:` files; two jobs "
             "run at a time; CPU time is what the jobs cost whatever else the machine ran):",
             "", "| rule | jobs | total wall time (s) | longest job (s) | total CPU time (s) | "
             "peak memory (MB) |", "|---|---:|---:|---:|---:|---:|"]
    for r in rules.itertuples():
        cpu = getattr(r, "total_cpu_s", float("nan"))
        lines.append(f"| {r.rule} | {r.jobs} | {r.total_wall_s:.0f} | {r.max_wall_s:.0f} | "
                     f"{cpu:.0f} | {r.peak_rss_mb:.0f} |")
    return "\n".join(lines)


def _success(r, suffix: str = "") -> str:
    """A Table 3 row's success rate with its CI, in % (columns ``success_rate{suffix}``,
    ``success_rate_low{suffix}``, ``success_rate_high{suffix}``)."""
    rate, low, high = (100 * getattr(r, f"success_rate{k}{suffix}") for k in ("", "_low", "_high"))
    return f"{rate:.1f} % [{low:.1f}, {high:.1f}]"


@block("numerics", compare="before")
def numerics_block(run: Path, before: Path) -> str:
    """The run against an earlier commit's (``docs.before``), the same machine kind."""
    return compare_runs(before, run)


@block("matmul", compare="bf16")
def matmul_block(run: Path, bf16: Path) -> str:
    """The run against the same study with ``training.matmul: bf16`` (``docs.bf16``)."""
    return compare_runs(run, bf16, ("fp32", "bf16"))


def compare_runs(before: Path, run: Path, names: tuple[str, str] = ("before", "after")) -> str:
    """Two runs of the default study compared (``before`` and ``run``, the same machine kind,
    called ``names`` in the table): each claim's verdict, each Table 3 cell and each rule's
    job time."""
    b, a = names
    # the commits the default runs' evaluations recorded, whatever the checkouts are now
    lines = [f"The run of commit {recorded_commit(before / 'results/eval')} ({b}) and that of "
             f"commit {recorded_commit(run / 'results/eval')} "
             f"({a}), both on {cpu_of(run)}:", "",
             f"| claim | verdict {b} | verdict {a} | moved |", "|---|---|---|---|"]
    claims = pd.read_csv(before / "results/claims.csv").merge(
        pd.read_csv(run / "results/claims.csv"), on="claim", suffixes=("_b", "_a"))
    for r in claims.itertuples():
        moved = "**yes**" if r.verdict_b != r.verdict_a else "no"
        lines.append(f"| {r.claim} | {r.verdict_b} | {r.verdict_a} | {moved} |")
    lines += ["", f"| task | method | success {b} | success {a} |", "|---|---|---:|---:|"]
    table = pd.read_csv(before / "results/table3.csv").merge(
        pd.read_csv(run / "results/table3.csv"), on=["task", "method"], suffixes=("_b", "_a"))
    for r in table.itertuples():
        lines.append(f"| {r.task} | {r.method} | {_success(r, '_b')} | {_success(r, '_a')} |")
    lines += ["", f"| rule | jobs | job time {b} (s) | {a} (s) | {a} / {b} |",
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


@block("three_d", "three_d")
def three_d_block(run: Path) -> str:
    """The study on the 3-D tasks (``snakemake three_d``): its Table 3, each claim's verdict
    beside the planar study's, and what it cost (its jobs' time and its folder's size)."""
    from auvpaper.bench import collect

    root = run / "results/three_d"
    jobs = collect(root / "benchmarks") if (root / "benchmarks").exists() else None
    cost = ""
    if jobs is not None and len(jobs):
        size = sum(f.stat().st_size for f in root.rglob("*") if f.is_file()) / 1e6
        cost = (f" Its {len(jobs)} benchmarked jobs took {jobs.wall_s.sum() / 60:.0f} min of "
                f"job time; `results/three_d/` holds {size:.0f} MB.")
    experts = pd.read_csv(root / "results/summary/experts.csv")
    experts = experts[experts.replicate.str.fullmatch(r"e\d+")]  # not the mean, min, ... rows
    tasks = [c.removeprefix("eval_").removesuffix("_success_rate") for c in experts.columns
             if c.startswith("eval_") and c.endswith("_success_rate")]
    rates = ", ".join(f"{t} {100 * experts[f'eval_{t}_success_rate'].mean():.0f} %"
                      for t in tasks)
    return (f"`results/three_d/`.{cost} The {len(experts)} experts' optimal snapshot pairs "
            f"return {experts.optimal_return_leader.mean():.0f} / "
            f"{experts.optimal_return_follower.mean():.0f} (leader / follower, mean over the "
            f"replicates) with success {100 * experts.optimal_success_rate.mean():.0f} % in "
            f"selection; in the evaluation they succeed in {rates}.\n\n"
            + (root / "results/table3.md").read_text()
            + "\n\nEach claim's verdict in the planar study and in the 3-D study "
            "(`results/three_d/claims_matrix.md`):\n\n" + (root / "claims_matrix.md").read_text())


def copied_block(run: Path, table: str) -> str:
    """A generated table of the run (``table``, relative to it), headed by its path."""
    return f"`{table}`:\n\n" + (run / table).read_text()


@block("table3")
def table3_block(run: Path) -> str:
    """Table 3 as the run wrote it (results/table3.md)."""
    return (run / "results/table3.md").read_text()


@block("layouts")
def layouts_block(run: Path) -> str:
    """The unseen layouts' answer (results/layouts/answer.md)."""
    return copied_block(run, "results/layouts/answer.md")


@block("mechanism", "mechanism")
def mechanism_block(run: Path) -> str:
    """The mechanism study's table (results/mechanism/table.md)."""
    return copied_block(run, "results/mechanism/table.md")


@block("mechanism_claims", "mechanism")
def mechanism_claims_block(run: Path) -> str:
    """The claims under each mechanism level (results/mechanism/claims_matrix.md)."""
    return copied_block(run, "results/mechanism/claims_matrix.md")


@block("mechanism_paper_sized", "mechanism")
def mechanism_paper_sized_block(run: Path) -> str:
    """Paper-sized studies drawn from the mechanism's seeds (more_seeds/paper_sized.md)."""
    return copied_block(run, "results/mechanism/more_seeds/paper_sized.md")


@block("draws_paper_sized", "draws_paper_sized")
def draws_paper_sized_block(run: Path) -> str:
    """The paper-sized draw of the nominal study and of each draw (results/draws/)."""
    return copied_block(run, "results/draws/paper_sized.md")


@block("design_costs")
def design_costs_block(run: Path) -> str:
    """The design calculation's inputs: CPU seconds of one expert and of one imitation seed
    (the run's benchmark files), and the optimum n* at three between / within ratios."""
    from auvpaper.bench import collect
    from auvpaper.config import kind_of, load_config
    from auvpaper.eval.design import optimal_seeds_per_expert, stage_costs
    from auvpaper.pipeline.provenance import cpu_kind

    config = load_config()
    imitation = [m for m, spec in config.methods.items() if kind_of(spec.kind).imitation]
    k = len(config.experts.seeds)
    c = stage_costs(collect(run / "benchmarks"), k, imitation)
    per = ", ".join(f"{m} {v:.0f}" for m, v in c["per_method"].items())
    stages = ", ".join(f"{r} {v:.0f}" for r, v in c["by_rule"].items())
    ratios = "; ".join(f"σ_between / σ_within = {r:g}: n* = "
                       f"{optimal_seeds_per_expert(c['c_expert'], c['c_seed'], r):.2f}"
                       for r in (2.0, 1.0, 0.5))
    played = recorded_commit(run / "results/eval")
    return (f"Measured in the default run ({played}, {cpu_kind()}; CPU "
            "seconds per job from `benchmarks/`, which the machine's other load does not "
            f"inflate): the {k} experts took {c['experts_cpu']:.0f} s ({stages}), "
            f"c_expert = {c['c_expert']:.0f} s per replicate; one seed of every imitation "
            f"method, training and evaluation ({per}): c_seed = {c['c_seed']:.0f} s. "
            f"So {ratios}.")


BENCH = "results/bench"  # the bench target's outputs (workflow/rules/bench.smk)


def _bench(run: Path, name: str):
    """A bench target's JSON output of ``run`` (None if the target has not run there)."""
    import json

    path = run / BENCH / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


@block("environment", "bench")
def environment_block(run: Path) -> str | None:
    """``auvpaper bench env`` of the bench target: agent-steps/s per number of parallel
    episodes."""
    rows = _bench(run, "environment")
    if rows is None:
        return None
    rows = rows if isinstance(rows, list) else [rows]
    passes = (f", the median of {rows[0]['repeats']} interleaved passes"
              if rows[0].get("repeats", 1) > 1 else "")
    lines = [f"`auvpaper bench env --json` (the bench target) on {cpu_of(run)}, "
             f"{rows[0]['steps']} steps each{passes}:", "",
             "| parallel episodes | agent-steps/s | ms per step |", "|---:|---:|---:|"]
    lines += [f"| {r['num_envs']:,} | {r['agent_steps_per_s']:,.0f} | "
              f"{1e3 * r['seconds'] / r['steps']:.3f} |" for r in rows]
    return "\n".join(lines)


@block("models", "bench")
def models_block(run: Path) -> str | None:
    """``auvpaper bench env --models planar six_dof three_d`` of the bench target: each vehicle
    model's agent-steps/s and its speed over the planar model's, with the passes' spread."""
    rows = _bench(run, "models")
    if rows is None:
        return None
    r0 = rows[0]
    lines = [f"`auvpaper bench env --models planar six_dof three_d --num-envs {r0['num_envs']}"
             f" --repeats {r0['repeats']} --json` (the bench target), {r0['steps']} steps, "
             f"the median of {r0['repeats']} interleaved passes:", "",
             "| model | agent-steps/s | of planar | one pass, fastest to slowest (s) |",
             "|---|---:|---:|---:|"]
    lines += [f"| {r['model']} | {r['agent_steps_per_s']:,.0f} | "
              f"{r['ratio_to_first_model']:.2f} | {min(r['pass_seconds']):.2f}-"
              f"{max(r['pass_seconds']):.2f} |" for r in rows]
    return "\n".join(lines)


@block("stacking", "bench")
def stacking_block(run: Path) -> str | None:
    """``auvpaper bench train --seeds 1 2 5 10`` of the bench target, IPPO and MAGAIL."""
    from auvpaper.pipeline.schedule import stacking_table

    results = [r for path in sorted((run / BENCH).glob("stacking_*.json"))
               for r in _bench(run, path.stem) or []]  # the bench target's methods
    if not results:
        return None
    factors = stacking_table(results)
    repeats = max(int(r.get("repeats", 1)) for r in results)
    how = (f" --repeat {repeats} --json` (the bench target; the fastest of {repeats} timings)"
           if repeats > 1 else " --json` (the bench target)")
    lines = [f"`auvpaper bench train --seeds 1 2 5 10 --episodes 300{how} on {cpu_of(run)}: "
             "aggregate training episodes/s of a group of K runs in one process, "
             "and a run's cost in the group relative to alone (the schedule's stacking factors):",
             "", "| method | K | episodes/s | cost per run vs alone |", "|---|---:|---:|---:|"]
    for r in results:
        lines.append(f"| {r['method']} | {r['seeds']} | {r['episodes_per_s']:.1f} | "
                     f"{factors[r['kind']][int(r['seeds'])]:.2f} |")
    return "\n".join(lines)


@block("kernels", "bench")
def kernels_block(run: Path) -> str | None:
    """``auvpaper bench kernels`` of the bench target: each kernel's rate, the CPU's best at
    its shapes, the ratio and its share of a training group."""
    out = _bench(run, "kernels")
    if out is None:
        return None
    blas = ", ".join(f"{b['internal_api']} {b['version']} ({b['architecture']})"
                     for b in out["blas"])
    lines = [f"`auvpaper bench kernels` (the bench target) on {out['cpu']}, BLAS {blas}: "
             f"{out['method']}, {out['seeds']} runs x {out['episodes_per_run']} episodes in one "
             f"group, {out['seconds']:.1f} s, of which the kernels {out['kernels_share']:.0%} and "
             f"the environment {out['environment_share']:.0%}:", "",
             "| kernel | share | GFLOP/s | best at its shapes | ratio | largest product |",
             "|---|---:|---:|---:|---:|---|"]
    for r in out["kernels"]:
        if r["ratio"] is None:
            continue
        m, k, n = r["largest_product"]
        lines.append(f"| {r['name']} | {r['share']:.0%} | {r['gflop_per_s']:.1f} | "
                     f"{r['best_gflop_per_s']:.1f} | {r['ratio']:.2f} | {m} x {k} x {n} |")
    if out.get("ppo_update_parts"):  # where the PPO step's time goes (bench_kernels)
        from auvpaper.bench_kernels import ppo_parts_line

        lines += ["", ppo_parts_line(out["ppo_update_parts"]) + "."]
    return "\n".join(lines)


# where the targets beyond the default run write (none of them counts in its size)
BEYOND_DEFAULT = ("results/variants", "results/formations", "results/methods",
                  "results/mechanism", "results/draws", "results/three_d", "results/bench",
                  "results/docs")


@block("runtime")
def runtime_block(run: Path) -> str:
    """One line: the default run's wall time from its Snakemake log, its CPU and results/'s size."""
    from auvpaper.pipeline.schedule import run_wall

    others = [run / folder for folder in BEYOND_DEFAULT]  # the targets beyond the default run
    size = sum(p.stat().st_size for p in (run / "results").rglob("*")
               if p.is_file() and not any(p.is_relative_to(o) for o in others))
    return (f"**{run_wall(run)}** of `snakemake --cores 2` on {cpu_of(run)} (from its log; "
            f"the install adds 1-2 min), `results/` {size / 1e6:,.0f} MB.")


@block("schedule", "bench")
def schedule_block(run: Path, cores=(1, 2, 4, 8, 16)) -> str:
    """The default run at ``cores`` (``auvpaper schedule``): the run's last complete Snakemake
    log for the job times, the folder's dry runs (its split at each number of cores), the bench
    target's stacking files (``auvpaper bench train --json``) for seed groups of other
    sizes."""
    from auvpaper.config import load_config
    from auvpaper.pipeline.schedule import (
        dry_run,
        load_stacking,
        parse_jobs,
        run_log,
        schedule_markdown,
        schedules,
    )

    log = run_log(run)
    stacking = sorted((run / BENCH).glob("stacking_*.json"))
    from auvpaper.kinds import EXPERT_KIND

    kinds = {name: m.kind for name, m in load_config().methods.items()} | {"expert": EXPERT_KIND}
    rows = schedules(parse_jobs(log.read_text(errors="replace")),
                     {c: dry_run(c, run) for c in cores}, load_stacking(stacking), kinds)
    return schedule_markdown(rows, log, cpu_of(run))


