"""The table of the methods beyond the paper's (``snakemake methods``, docs/methods.md): each
method's final normalised returns and its success rate on every evaluation task, with CIs.

Cells are computed as Table 3's (``auvpaper.eval.table3.success_cell``) and the scores' (a
t-interval over the runs' units, the expert replicates for a method that learns from one),
here as means over seeds, so a row of a paper method equals its Table 3 cell."""

from __future__ import annotations

import pandas as pd

from auvpaper.eval.stats import Bootstrap, estimate
from auvpaper.eval.summary import normalised_units
from auvpaper.eval.table3 import success_cell


def methods_table(evaluation: pd.DataFrame, training: pd.DataFrame, methods: list[str],
                  tasks: list[str], agents: tuple[str, ...], settings: Bootstrap
                  ) -> pd.DataFrame:
    """One row per method: ``normalised_{agent}`` (final return / its expert's, mean over
    seeds) and ``success_{task}``, each with ``_low`` and ``_high`` (95 % CI)."""
    rows = []
    for method in methods:
        row: dict = {"method": method}
        for agent in agents:
            t = training[(training.method == method) & (training.agent == agent)]
            if t.empty:
                raise ValueError(f"training summary has no rows of method {method!r}, agent "
                                 f"{agent!r}")
            e = estimate(t.normalised_final, settings, "mean", normalised_units(t))
            row.update({f"normalised_{agent}": e.mean, f"normalised_{agent}_low": e.low,
                        f"normalised_{agent}_high": e.high})
        for task in tasks:
            c = success_cell(evaluation, method, task, settings)
            row.update({f"success_{task}": c["success_rate"],
                        f"success_{task}_low": c["success_rate_low"],
                        f"success_{task}_high": c["success_rate_high"]})
        row["seeds"] = int(len(training[training.method == method]) // len(agents))
        rows.append(row)
    return pd.DataFrame(rows)
