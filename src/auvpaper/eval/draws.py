"""Draws of the study side by side: does a second draw (other seeds; or another CPU kind, whose
floating-point path makes another draw) reproduce the first's Table 3 and verdicts?

One row per Table 3 cell and per claim. Per draw its point, its 95 % interval (two-level for
the methods that learn from an expert, ``auvpaper.eval.stats``) and, for a claim, its verdict
and key part (the first part, all runs, as the verdict matrix). Then, over every pair of
draws: whether each one's point lies inside the other's interval (``points_inside``), whether
the intervals overlap (``overlap``), whether the verdicts agree (``same_verdict``) and whether
one draw supports a claim that another does not support (``contradiction``): the failure a
study must not show when it is drawn again.
"""

from __future__ import annotations

from itertools import permutations

import numpy as np
import pandas as pd

SUPPORTED, NOT_SUPPORTED = "supported", "not supported"


def inside(point: float, low: float, high: float) -> bool:
    return bool(np.isfinite(low) and np.isfinite(high) and low <= point <= high)


def pair_checks(row: dict, names: list[str]) -> dict:
    """The pair checks of one row holding ``{name}_point``, ``_low``, ``_high`` per draw."""
    points = all(inside(row[f"{a}_point"], row[f"{b}_low"], row[f"{b}_high"])
                 for a, b in permutations(names, 2))
    overlap = all(max(row[f"{a}_low"], row[f"{b}_low"]) <= min(row[f"{a}_high"],
                                                                row[f"{b}_high"])
                  for a, b in permutations(names, 2))
    return {"points_inside": points, "overlap": bool(overlap)}


def table3_rows(tables: dict[str, pd.DataFrame]) -> list[dict]:
    """A row per Table 3 cell (task, algorithm) of the first draw: each draw's success rate."""
    names = list(tables)
    rows = []
    for cell in tables[names[0]].itertuples():
        row = {"kind": "table3", "item": f"{cell.task} {cell.algorithm}"}
        for name in names:
            t = tables[name]
            m = t[(t.task == cell.task) & (t.algorithm == cell.algorithm)]
            if m.empty:
                raise ValueError(f"draw {name}'s Table 3 has no cell {cell.task} {cell.algorithm}")
            r = m.iloc[0]
            row |= {f"{name}_point": float(r.success_rate), f"{name}_low":
                    float(r.success_rate_low), f"{name}_high": float(r.success_rate_high)}
        rows.append(row | pair_checks(row, names))
    return rows


def claim_rows(claims: dict[str, tuple[pd.DataFrame, pd.DataFrame]]) -> list[dict]:
    """A row per claim of the first draw: each draw's verdict and key part with its CI.
    ``claims``: draw -> (claims.csv, claims_parts.csv)."""
    names = list(claims)
    rows = []
    for claim in claims[names[0]][0].claim:
        row = {"kind": "claim", "item": claim}
        verdicts = []
        for name in names:
            table, parts = claims[name]
            verdict = table.loc[table.claim == claim, "verdict"]
            key = parts[(parts.claim == claim) & (parts.subset == "all")]
            if verdict.empty or key.empty:
                raise ValueError(f"draw {name} did not judge claim {claim}")
            k = key.iloc[0]
            verdicts.append(verdict.iloc[0])
            row |= {f"{name}_verdict": verdict.iloc[0], f"{name}_part": k.part,
                    f"{name}_point": float(k.point), f"{name}_low": float(k.low),
                    f"{name}_high": float(k.high)}
        row |= pair_checks(row, names)
        row["same_verdict"] = len(set(verdicts)) == 1
        row["contradiction"] = SUPPORTED in verdicts and NOT_SUPPORTED in verdicts
        rows.append(row)
    return rows


def compare_draws(tables: dict[str, pd.DataFrame],
                  claims: dict[str, tuple[pd.DataFrame, pd.DataFrame]]) -> pd.DataFrame:
    """Table 3 cells, then claims, of every draw side by side (the first draw's order)."""
    if list(tables) != list(claims) or len(tables) < 2:
        raise ValueError(f"compare at least two draws, the same in both: Table 3 of "
                         f"{list(tables)}, claims of {list(claims)}")
    return pd.DataFrame(table3_rows(tables) + claim_rows(claims))


def summary(table: pd.DataFrame) -> dict[str, list[str]]:
    """What holds in every draw and what does not, by item."""
    cells, claims = table[table.kind == "table3"], table[table.kind == "claim"]

    def where(rows: pd.DataFrame, column: str, value: bool = True) -> list[str]:
        return list(rows[rows[column].astype(bool) == value].item)

    return {"cells_disjoint": where(cells, "overlap", False),
            "cells_point_outside": where(cells, "points_inside", False),
            "claims_same_verdict": where(claims, "same_verdict"),
            "claims_verdict_moved": where(claims, "same_verdict", False),
            "claims_contradicted": where(claims, "contradiction")}
