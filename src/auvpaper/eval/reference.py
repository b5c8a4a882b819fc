"""A run checked against a published one (``auvpaper compare RUN [REFERENCE]``).

The reference is a small JSON file of per-run values (``write_reference``, rule ``reference``:
``results/reference.json``): each Table 3 cell's per-seed success rates with their expert
replicates and episodes, and each claim's verdict with its parts' per-seed values, CIs and the
CPU, commit and date of the run. The published one ships with the package
(``auvpaper/resources/reference.json``, the README's numbers).

``compare`` sets a run beside it, cell by cell and claim by claim:
- a Table 3 cell *agrees* when the CI of the difference run - reference (two independent
  studies, each at its own units, the episodes' binomial noise) contains 0 at the
  Bonferroni level over the cells (1 - alpha / cells): a draw of the same study differs by
  less than that four times in five, a broken install usually by more;
- a claim: both verdicts, whether they are the same, and whether one run supports what the
  other does not support (``contradiction``), the failure a draw must not show; its key part
  (the first) as in ``auvpaper.eval.draws``: each point inside the other's CI, the CIs overlap.
"""

from __future__ import annotations

import datetime
import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Bootstrap
from auvpaper.data.commits import UNKNOWN, recorded_commit, recorded_date
from auvpaper.data.demos import git_commit
from auvpaper.eval.draws import NOT_SUPPORTED, SUPPORTED, pair_checks
from auvpaper.eval.stats import at_confidence, difference, estimate
from auvpaper.io import write_text

REFERENCE_VERSION = 1
PACKAGED = Path(__file__).resolve().parents[1] / "resources" / "reference.json"


def run_about(evaluation: str | os.PathLike, cpu: str, experts: list[int],
              seeds: list[int]) -> dict:
    """The reference's ``about``: the commit and date the run's evaluation episodes were played
    at (its HDF5 traces' record, so a re-judge at a later checkout keeps the run's; the
    checkout's commit and today only where no trace records them), the CPU and the design."""
    played = recorded_commit(Path(evaluation))
    commit = git_commit()[:7] if played == UNKNOWN else played
    date = recorded_date(Path(evaluation)) or datetime.date.today().isoformat()
    return {"cpu": cpu, "commit": commit, "date": date,
            "experts": [int(s) for s in experts], "seeds": [int(s) for s in seeds]}


def _values(text) -> list[float]:
    return [] if pd.isna(text) or text == "" else [float(v) for v in str(text).split()]


def reference_data(table3: pd.DataFrame, evaluation: pd.DataFrame, claims: pd.DataFrame,
                   parts: pd.DataFrame, about: dict) -> dict:
    """The reference of one run from its tables (results/table3.csv, eval/summary.csv,
    claims.csv, claims_parts.csv) and ``about`` (cpu, commit, date, design)."""
    cells = []
    for c in table3.itertuples():
        e = evaluation[(evaluation.method == c.method) & (evaluation.task == c.task)]
        e = e.sort_values("seed")
        experts = (pd.to_numeric(e.expert, errors="coerce") if "expert" in e
                   else pd.Series(np.nan, index=e.index))
        cells.append({"task": c.task, "algorithm": c.algorithm, "method": c.method,
                      "seeds": [int(s) for s in e.seed],
                      "experts": [None if np.isnan(x) else int(x) for x in experts],
                      "success_rate": [float(v) for v in e.success_rate],
                      "episodes": [int(v) for v in e.episodes],
                      "point": float(c.success_rate), "low": float(c.success_rate_low),
                      "high": float(c.success_rate_high)})
    whole = parts[parts.subset == "all"]
    judged = []
    for c in claims.itertuples():
        judged.append({"claim": c.claim, "verdict": c.verdict, "parts": [
            {"part": p.part, "point": float(p.point), "low": float(p.low),
             "high": float(p.high), "result": int(p.result),
             "values_a": _values(p.values_a), "values_b": _values(p.values_b)}
            for p in whole[whole.claim == c.claim].itertuples()]})
    return {"version": REFERENCE_VERSION, "about": about, "table3": cells, "claims": judged}


def write_reference(data: dict, path: str | os.PathLike) -> None:
    write_text(path, json.dumps(data, indent=1) + "\n")


def load_reference(path: str | os.PathLike) -> dict:
    """A reference file, checked: its version and the sections ``compare`` reads."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"reference {p}: not a readable JSON file ({exc})") from exc
    if data.get("version") != REFERENCE_VERSION:
        raise ValueError(f"reference {p}: version {data.get('version')!r}, this auvpaper reads "
                         f"version {REFERENCE_VERSION}")
    for key in ("about", "table3", "claims"):
        if key not in data:
            raise ValueError(f"reference {p}: no {key!r} section")
    return data


def run_reference(run: str | os.PathLike, about: dict | None = None) -> dict:
    """The reference data of a run folder (its results/ tables), for comparing."""
    r = Path(run) / "results"
    files = {name: r / name for name in ("table3.csv", "eval/summary.csv", "claims.csv",
                                         "claims_parts.csv")}
    missing = [str(f) for f in files.values() if not f.is_file()]
    if missing:
        raise ValueError(f"run {run}: no {', '.join(missing)} (run snakemake there first)")
    table3, evaluation, claims, parts = (pd.read_csv(f) for f in files.values())
    if (r / "reference.json").is_file():
        about = about or json.loads((r / "reference.json").read_text()).get("about")
    return reference_data(table3, evaluation, claims, parts, about or {})


def _cell(c: dict) -> tuple[np.ndarray, np.ndarray, float | None]:
    """A cell's per-seed rates, their expert replicates (NaN: none) and episodes per run."""
    groups = [np.nan if x is None else x for x in c["experts"]]
    return np.asarray(c["success_rate"], float), np.asarray(groups, float), \
        float(np.mean(c["episodes"])) if c["episodes"] else None


def compare(run: dict, reference: dict, settings: Bootstrap) -> pd.DataFrame:
    """Table 3 cells, then claims, of ``run`` beside ``reference`` (both reference data)."""
    rows = []
    ref_cells = {(c["task"], c["algorithm"]): c for c in reference["table3"]}
    cells = [c for c in run["table3"] if (c["task"], c["algorithm"]) in ref_cells]
    level = at_confidence(settings, 1 - (1 - settings.confidence) / max(len(cells), 1))
    for c in cells:
        ref = ref_cells[c["task"], c["algorithm"]]
        (va, ga, ea), (vb, gb, eb) = _cell(c), _cell(ref)
        ours = estimate(va, settings, "mean", ga, ea)
        theirs = estimate(vb, settings, "mean", gb, eb)
        d = difference(va, vb, level, "mean", ga, gb, episodes=ea)
        rows.append({"kind": "table3", "item": f"{c['task']} {c['algorithm']}",
                     "run_point": ours.point, "run_low": ours.low, "run_high": ours.high,
                     "reference_point": theirs.point, "reference_low": theirs.low,
                     "reference_high": theirs.high, "difference_point": d.point,
                     "difference_low": d.low, "difference_high": d.high,
                     "agrees": bool(d.low <= 0 <= d.high) if np.isfinite(d.low) else False})
    ref_claims = {c["claim"]: c for c in reference["claims"]}
    for c in run["claims"]:
        ref = ref_claims.get(c["claim"])
        if ref is None or not c["parts"] or not ref["parts"]:
            continue
        a, b = c["parts"][0], ref["parts"][0]
        verdicts = {c["verdict"], ref["verdict"]}
        row = {"kind": "claim", "item": c["claim"], "part": a["part"],
               "run_point": a["point"], "run_low": a["low"], "run_high": a["high"],
               "reference_point": b["point"], "reference_low": b["low"],
               "reference_high": b["high"], "run_verdict": c["verdict"],
               "reference_verdict": ref["verdict"],
               "same_verdict": c["verdict"] == ref["verdict"],
               "contradiction": {SUPPORTED, NOT_SUPPORTED} <= verdicts}
        rows.append(row | pair_checks(row, ["run", "reference"]))
    return pd.DataFrame(rows)


def format_comparison(table: pd.DataFrame, run: dict, reference: dict) -> str:
    """The comparison as Markdown: the two runs named, the cells, the claims, a summary."""
    def name(d: dict) -> str:
        a = d.get("about") or {}
        return ", ".join(str(a[k]) for k in ("cpu", "commit", "date") if a.get(k)) or "unnamed"

    def ci(r, side: str, scale: float, fmt: str) -> str:
        lo, hi = r[f"{side}_low"], r[f"{side}_high"]
        inner = "" if pd.isna(lo) else f" [{lo * scale:{fmt}}, {hi * scale:{fmt}}]"
        return f"{r[f'{side}_point'] * scale:{fmt}}{inner}"

    lines = [f"Run: {name(run)}", f"Reference: {name(reference)}", ""]
    cells = table[table.kind == "table3"]
    if len(cells):
        lines += ["Table 3, success rate in % (95 % CI); run - reference with its CI at 1 - 0.05 "
                  "/ cells:", "", "| cell | run | reference | run - reference | agrees |",
                  "|---|---:|---:|---:|---|"]
        for _, r in cells.iterrows():
            lines.append(f"| {r['item']} | {ci(r, 'run', 100, '.1f')} | "
                         f"{ci(r, 'reference', 100, '.1f')} | "
                         f"{ci(r, 'difference', 100, '+.1f')} | "
                         f"{'yes' if r.agrees else '**no**'} |")
    claims = table[table.kind == "claim"]
    if len(claims):
        lines += ["", "Claims: verdicts and the key part (first part) with its 95 % CI:", "",
                  "| claim | run | reference | same verdict | points inside the other's CI |",
                  "|---|---|---|---|---|"]
        for _, r in claims.iterrows():
            lines.append(f"| {r['item']} | **{r.run_verdict}** {ci(r, 'run', 1, '+.3g')} | "
                         f"**{r.reference_verdict}** {ci(r, 'reference', 1, '+.3g')} | "
                         f"{'yes' if r.same_verdict else '**no**'} | "
                         f"{'yes' if r.points_inside else 'no'} |")
    lines += ["", *summary_lines(table)]
    return "\n".join(lines) + "\n"


def summary_lines(table: pd.DataFrame) -> list[str]:
    cells, claims = table[table.kind == "table3"], table[table.kind == "claim"]
    off = list(cells[~cells.agrees.astype(bool)].item) if len(cells) else []
    moved = list(claims[~claims.same_verdict.astype(bool)].item) if len(claims) else []
    contra = list(claims[claims.contradiction.astype(bool)].item) if len(claims) else []
    verdict = ("consistent with the reference: a draw of the same study"
               if not off and not contra else
               "NOT consistent with the reference: look at the cells and claims named")
    return [f"- Table 3 cells that differ beyond their intervals: {', '.join(off) or 'none'}.",
            f"- Claims whose verdict moved: {', '.join(moved) or 'none'}; supported in one and "
            f"not supported in the other: {', '.join(contra) or 'none'}.",
            f"- Reading: {verdict}."]
