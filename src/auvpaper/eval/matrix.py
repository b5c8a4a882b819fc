"""The verdict matrix: each claim's verdict in the nominal study and in every study variant.

A verdict that is the same in every study is ``robust``: a finding about the methods under every
assumption we tried. One that changes is about our simulator's assumptions, not the methods.
The key estimate of a claim is its first part (``claims_parts.csv``, all seeds).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

VERDICTS = ("supported", "not supported", "inconclusive", "not applicable")


def key_estimate(parts: pd.DataFrame, claim: str) -> str:
    """'part: point [low, high]' of the claim's first part over all seeds, or '' if none."""
    rows = parts[(parts.claim == claim) & (parts.subset == "all")]
    if rows.empty:
        return ""
    r = rows.iloc[0]
    interval = "" if np.isnan(r.low) else f" [{r.low:+.3g}, {r.high:+.3g}]"
    return f"{r.part}: {r.point:+.3g}{interval}"


def verdict_matrix(studies: dict[str, tuple[pd.DataFrame, pd.DataFrame]]) -> pd.DataFrame:
    """One row per claim of the first study: per study its verdict, key estimate and
    minimum detectable effect (80 % power) of its open parts; ``robust`` is True when every
    study that judged the claim gave the same verdict. ``studies``: name -> (claims.csv,
    claims_parts.csv), the nominal first."""
    names = list(studies)
    first = studies[names[0]][0]
    rows = []
    for _, claim in first.iterrows():
        row = {"claim": claim.claim, "statement": claim.statement}
        verdicts = []
        for name in names:
            table, parts = studies[name]
            match = table[table.claim == claim.claim]
            verdict = match.verdict.iloc[0] if len(match) else ""
            row[f"{name}_verdict"] = verdict
            row[f"{name}_estimate"] = key_estimate(parts, claim.claim)
            mde = match.mde_80.iloc[0] if len(match) else ""
            row[f"{name}_mde_80"] = "" if pd.isna(mde) else mde
            if verdict:
                verdicts.append(verdict)
        row["robust"] = len(set(verdicts)) == 1 and len(verdicts) == len(names)
        rows.append(row)
    return pd.DataFrame(rows)


def claims_with_robustness(claims: pd.DataFrame, matrix: pd.DataFrame,
                           studies: list[str]) -> pd.DataFrame:
    """The nominal claims table with the matrix's ``robust`` column and ``differs_in``: the
    studies (variants) whose verdict differs from the nominal one, or that did not judge the
    claim (docs/variants.md: the nominal claims table gains the robustness of each verdict)."""
    m = matrix.set_index("claim")
    out = claims.copy()
    nominal, variants = studies[0], studies[1:]
    out["robust"] = [bool(m.loc[c, "robust"]) for c in out.claim]
    out["differs_in"] = [" ".join(v for v in variants
                                  if m.loc[c, f"{v}_verdict"] != m.loc[c, f"{nominal}_verdict"])
                         for c in out.claim]
    return out
