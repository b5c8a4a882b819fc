"""Refresh docs/ and the README's generated blocks from a finished pipeline run.

    python docs/refresh.py [--wall "18 min 11 s"]

Copies the figures and tables shown in the README into docs/, and rewrites the README blocks
between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` from results/ (so no number there is
typed by hand). ``--wall`` is the measured wall time of the run (the shell measures it, not a
file), kept from the README if not given.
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
FIGURES = ["vehicle_calibration", "scenarios", "fig08", "fig09", "fig10", "fig12", "fig14"]


def block(readme: str, name: str, text: str) -> str:
    pattern = re.compile(f"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)
    if not pattern.search(readme):
        raise SystemExit(f"README has no block {name}")
    return pattern.sub(lambda m: m.group(1) + text.rstrip() + "\n" + m.group(2), readme)


def experts_block() -> str:
    sel = pd.read_csv(ROOT / "results/experts/selection.csv")
    trained = len(pd.read_csv(ROOT / "results/experts/train/curve.csv"))
    mode = "greedy" if sel.greedy.iloc[0] else "sampled"
    lines = [f"`train_expert`: {trained:,} episodes. `results/experts/selection.csv` (joint "
             f"rollouts of the chosen pairs, {sel.episodes.iloc[0]} episodes each, actions "
             f"{mode}):", "",
             "| selection | agent | snapshot (episode) | mean return | s.e. | success | target |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for r in sel.itertuples():
        se = r.std_return / r.episodes ** 0.5
        lines.append(f"| {r.selection} | {r.agent} | {r.checkpoint_episode} | "
                     f"{r.mean_return:.1f} | {se:.1f} | {r.success_rate:.2f} | {r.target:.0f} |")
    demo = []
    for name in ("optimal", "suboptimal"):
        out = subprocess.run([sys.executable, "-m", "auvpaper.cli", "demos", "inspect",
                              str(ROOT / f"results/demos/{name}.h5"), "--json"],
                             capture_output=True, text=True, check=True).stdout
        info = json.loads(out)
        a = info["agents"]
        demo.append(f"{name} {a['leader']['mean_return']:.1f} / {a['follower']['mean_return']:.1f}"
                    f", success {info['success_rate']:.2f} ({info['episodes']} episodes)")
    lines.append("")
    lines.append("Demonstration files (other episodes than the selection's, `auvpaper demos "
                 "inspect`): " + "; ".join(demo) + ".")
    return "\n".join(lines)


def training_block() -> str:
    t = pd.read_csv(ROOT / "results/summary/training.csv")
    expert = t.groupby("agent").expert_return.first()
    lines = [f"Mean over seeds (± s.d.) of the return over the last 10 % of episodes, and the "
             f"episodes until the trailing 100-episode mean reached 90 % of the optimal expert's "
             f"({expert['leader']:.1f} leader, {expert['follower']:.1f} follower):", "",
             "| method | leader final | follower final | leader: episodes to 90 % | "
             "follower: episodes to 90 % |", "|---|---:|---:|---:|---:|"]
    for method, g in t.groupby("method", sort=False):
        cells = []
        for agent in ("leader", "follower"):
            f = g[g.agent == agent].final_return
            cells.append(f"{f.mean():.1f} ± {f.std():.1f}")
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


def claims_block() -> str:
    c = pd.read_csv(ROOT / "results/claims.csv")
    parts = []
    for verdict in ("supported", "not supported", "inconclusive"):
        names = ", ".join(c[c.verdict == verdict].claim) or "none"
        parts.append(f"**{verdict}**: {names}")
    return ("Claims (`results/claims.md`, copy [docs/claims.md](docs/claims.md)): "
            + "; ".join(parts) + ".")


def bench_block(wall: str) -> str:
    rules = pd.read_csv(ROOT / "results/benchmarks_per_rule.csv")
    lines = [f"The whole pipeline, `snakemake --cores 2` from a fresh clone on this machine "
             f"(2-core Intel Xeon VM): **{wall}**. Where the time goes "
             "(`results/benchmarks_per_rule.csv`, from the rules' `benchmark:` files; two jobs "
             "run at a time):", "",
             "| rule | jobs | total wall time (s) | longest job (s) | peak memory (MB) |",
             "|---|---:|---:|---:|---:|"]
    for r in rules.itertuples():
        lines.append(f"| {r.rule} | {r.jobs} | {r.total_wall_s:.0f} | {r.max_wall_s:.0f} | "
                     f"{r.peak_rss_mb:.0f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall", help='measured wall time of the run, e.g. "18 min 11 s"')
    args = ap.parse_args()
    docs = ROOT / "docs"
    for name in FIGURES:
        shutil.copy(ROOT / "figures" / f"{name}.png", docs / f"{name}.png")
    for name in ("table3", "claims"):
        shutil.copy(ROOT / "results" / f"{name}.md", docs / f"{name}.md")
    readme = (ROOT / "README.md").read_text()
    wall = args.wall
    if wall is None:
        m = re.search(r"this machine \(2-core Intel Xeon VM\): \*\*(.+?)\*\*", readme)
        wall = m.group(1) if m else "not measured"
    readme = block(readme, "table3", (ROOT / "results/table3.md").read_text())
    readme = block(readme, "experts", experts_block())
    readme = block(readme, "training", training_block())
    readme = block(readme, "claims", claims_block())
    readme = block(readme, "bench", bench_block(wall))
    (ROOT / "README.md").write_text(readme)


if __name__ == "__main__":
    main()
