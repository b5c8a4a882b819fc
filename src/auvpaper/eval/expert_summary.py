"""The expert replicates' spread (``results/summary/experts.csv``, docs/learning.md).

One row per replicate k (an ``experts.seeds`` value, files ``results/experts/e{k}/``):
- from its ``selection.csv`` (joint rollouts of the chosen pairs, ``experts.select_episodes``):
  for the optimal and the sub-optimal pair, the leader's and the follower's snapshot episode,
  their mean returns and the pair's success rate (``{selection}_leader_episode``,
  ``{selection}_return_leader``, ``{selection}_success_rate``, ...);
- from its evaluation (``results/eval/expert/e{k}/metrics.csv``, the optimal pair on every
  evaluation task, ``evaluation.episodes``): ``eval_{task}_return_leader``,
  ``eval_{task}_return_follower``, ``eval_{task}_success_rate``.

Then four rows over the replicates, named in ``replicate``: ``mean``, ``min``, ``max`` and ``std``
(sample standard deviation, ddof 1; empty with a single replicate). Snapshot episodes are
identifiers, not measurements, so they are left empty in those rows.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from auvpaper.io import write_csv

SELECTIONS = ("optimal", "suboptimal")
AGGREGATES = ("mean", "min", "max", "std")
EXPERT_METHOD = "expert"  # the method name of the experts' evaluation rows


def _selection_cells(replicate: int, table: pd.DataFrame, where: str,
                     agents: tuple[str, ...]) -> dict:
    cells = {}
    for name in SELECTIONS:
        rows = table[table.selection == name].set_index("agent")
        missing = [a for a in agents if a not in rows.index]
        if missing or len(rows) != len(agents):
            raise ValueError(f"{where}: expert replicate {replicate} needs one {name!r} row per "
                             f"agent {list(agents)}, has {sorted(rows.index)}")
        for agent in agents:
            cells[f"{name}_{agent}_episode"] = int(rows.loc[agent, "checkpoint_episode"])
        for agent in agents:
            cells[f"{name}_return_{agent}"] = float(rows.loc[agent, "mean_return"])
        cells[f"{name}_success_rate"] = float(rows.loc["leader", "success_rate"])  # the pair's
    return cells


def _evaluation_cells(replicate: int, table: pd.DataFrame, where: str,
                      agents: tuple[str, ...]) -> dict:
    wrong = table[(table.method != EXPERT_METHOD) | (table.seed != replicate)]
    if len(wrong):
        r = wrong.iloc[0]
        raise ValueError(f"{where}: expected the rows of method {EXPERT_METHOD!r}, seed "
                         f"{replicate} (expert replicate e{replicate}); found {r.method!r} seed "
                         f"{r.seed}")
    if table.task.duplicated().any():
        raise ValueError(f"{where}: task {table.task[table.task.duplicated()].iloc[0]!r} twice")
    cells = {}
    for _, r in table.iterrows():
        for agent in agents:
            cells[f"eval_{r.task}_return_{agent}"] = float(r[f"return_{agent}"])
        cells[f"eval_{r.task}_success_rate"] = float(r.success_rate)
    return cells


def expert_table(selections: Mapping[int, pd.DataFrame], evaluations: Mapping[int, pd.DataFrame],
                 sources: Mapping[int, tuple[str, str]] | None = None,
                 *, agents: tuple[str, ...]) -> pd.DataFrame:
    """The replicates' rows (sorted by replicate) and the ``AGGREGATES`` rows over them.

    ``selections`` / ``evaluations``: replicate -> its ``selection.csv`` / evaluation
    ``metrics.csv``; ``sources``: replicate -> their paths, for error messages."""
    if not selections:
        raise ValueError("no expert replicate given (experts.seeds is empty)")
    if set(selections) != set(evaluations):
        raise ValueError(f"expert replicates with a selection {sorted(selections)} differ from "
                         f"those with an evaluation {sorted(evaluations)}")
    rows = []
    for k in sorted(selections):
        sel_src, eval_src = (sources or {}).get(k, (f"selection of e{k}", f"evaluation of e{k}"))
        rows.append({"replicate": f"e{k}", "expert_seed": k,
                     **_selection_cells(k, selections[k], sel_src, agents),
                     **_evaluation_cells(k, evaluations[k], eval_src, agents)})
    frame = pd.DataFrame(rows)
    tasks = {tuple(sorted(c for c in r if c.startswith("eval_"))) for r in rows}
    if len(tasks) > 1:
        raise ValueError(f"the expert replicates were evaluated on different tasks: {tasks}")
    measured = [c for c in frame.columns if c not in ("replicate", "expert_seed")
                and not c.endswith("_episode")]
    values = frame[measured].astype(float)
    stats = {"mean": values.mean(), "min": values.min(), "max": values.max(),
             "std": values.std(ddof=1)}  # NaN with one replicate
    extra = pd.DataFrame([{"replicate": name, **stats[name].to_dict()} for name in AGGREGATES])
    out = pd.concat([frame, extra], ignore_index=True)[list(frame.columns)]
    out["expert_seed"] = out["expert_seed"].astype("Int64")
    for c in out.columns:
        if c.endswith("_episode"):
            out[c] = out[c].astype("Int64")
    return out


def write_expert_table(selections: Mapping[int, str | Path], evaluations: Mapping[int, str | Path],
                       path: str | Path, agents: tuple[str, ...]) -> pd.DataFrame:
    """Read every replicate's ``selection.csv`` and evaluation ``metrics.csv`` (replicate ->
    path), write :func:`expert_table` of the formation's ``agents`` to ``path`` and return
    it."""
    sources = {k: (str(selections[k]), str(evaluations.get(k, "?"))) for k in selections}
    table = expert_table({k: pd.read_csv(p) for k, p in selections.items()},
                         {k: pd.read_csv(p) for k, p in evaluations.items()}, sources,
                         agents=agents)
    write_csv(table, path)
    return table


def eval_tasks(table: pd.DataFrame) -> list[str]:
    """The evaluation tasks of an expert table, in column order."""
    suffix = "_success_rate"
    return [c[len("eval_"):-len(suffix)] for c in table.columns
            if c.startswith("eval_") and c.endswith(suffix)]


def experts_markdown(table: pd.DataFrame) -> str:
    """A markdown table of :func:`expert_table`: per replicate and over them, the selected
    pairs' returns (leader / follower) and success, and the optimal pair's evaluation."""
    def pair(r, a: str, b: str, digits: int = 1) -> str:
        x, y = r[a], r[b]
        if pd.isna(x) and pd.isna(y):
            return ""
        return f"{x:.{digits}f} / {y:.{digits}f}"

    def rate(x) -> str:
        return "" if pd.isna(x) else f"{100 * x:.1f} %"

    def snapshots(r, name: str) -> str:
        lead, follow = r[f"{name}_leader_episode"], r[f"{name}_follower_episode"]
        return "" if pd.isna(lead) else f"{int(lead)} / {int(follow)}"

    tasks = eval_tasks(table)
    head = ["replicate"]
    for name in SELECTIONS:
        head += [f"{name}: snapshots L / F", f"{name}: return L / F", f"{name}: success"]
    head += [f"evaluation {t}: return L / F (success)" for t in tasks]
    # success rates in %, the standard deviation's in points
    lines = ["| " + " | ".join(head) + " |",
             "|---|" + "|".join("---:" for _ in head[1:]) + "|"]
    for _, r in table.iterrows():
        cells = [str(r.replicate)]
        for name in SELECTIONS:
            cells += [snapshots(r, name),
                      pair(r, f"{name}_return_leader", f"{name}_return_follower"),
                      rate(r[f"{name}_success_rate"])]
        for t in tasks:
            ret = pair(r, f"eval_{t}_return_leader", f"eval_{t}_return_follower")
            cells.append(f"{ret} ({rate(r[f'eval_{t}_success_rate'])})" if ret else "")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
