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


def success_differences(summaries: dict[str, pd.DataFrame], settings) -> pd.DataFrame:
    """Each variant's success rate against the nominal study's, per task and method both
    evaluated: variant - nominal, mean over the runs, with its CI paired by seed (a seed's
    runs share their seed and expert replicate across studies, so the difference is taken
    per unit; ``auvpaper.eval.stats.difference`` with the episodes' binomial floor).
    ``summaries``: study -> its results/eval/summary.csv, the nominal first. ``moved``:
    "higher" / "lower" where the CI excludes 0, else "not resolved"."""
    from auvpaper.eval.stats import difference

    names = list(summaries)
    nominal = _sampled(summaries[names[0]])
    rows = []
    for name in names[1:]:
        variant = _sampled(summaries[name])
        for (task, method), v in variant.groupby(["task", "method"], sort=False):
            n = nominal[(nominal.task == task) & (nominal.method == method)]
            if n.empty:
                continue
            episodes = int(min(v.episodes.min(), n.episodes.min()))
            d = difference(v.success_rate.to_numpy(), n.success_rate.to_numpy(), settings,
                           "mean", groups_a=v.expert.to_numpy(), groups_b=n.expert.to_numpy(),
                           pairs_a=v.seed.to_numpy(), pairs_b=n.seed.to_numpy(),
                           episodes=episodes)
            moved = ("higher" if d.low > 0 else "lower" if d.high < 0 else "not resolved")
            rows.append({"study": name, "task": task, "method": method,
                         "nominal": n.success_rate.mean(), "variant": v.success_rate.mean(),
                         "difference": d.point, "low": d.low, "high": d.high,
                         "paired": bool(sorted(v.seed) == sorted(n.seed)), "moved": moved})
    return pd.DataFrame(rows, columns=["study", "task", "method", "nominal", "variant",
                                       "difference", "low", "high", "paired", "moved"])


def _sampled(summary: pd.DataFrame) -> pd.DataFrame:
    """An evaluation summary's rows of sampled actions (the study's own evaluation)."""
    if "greedy" in summary:
        summary = summary[~summary.greedy.astype(bool)]
    if "expert" not in summary:
        summary = summary.assign(expert=np.nan)
    return summary
