"""Training summary (``results/summary/training.csv``): one row per (method, seed, agent).

``final_return``: mean evaluation-reward return over the last 10 % of the run's episodes;
``expert_return``: the optimal expert's return for that agent (``selection.csv``);
``episodes_to_90pct``: the first episode at which the mean over the trailing ``window`` episodes
reaches 90 % of the expert's return (empty if never).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.io import atomic_path

SUMMARY_COLUMNS = ["method", "seed", "agent", "final_return", "expert_return",
                   "episodes_to_90pct", "episodes"]
AGENT_COLUMNS = {"leader": "return_leader", "follower": "return_follower"}


def episodes_to_fraction(returns: np.ndarray, target: float, window: int) -> float:
    """First 1-based episode where the trailing mean over ``window`` episodes >= target."""
    if len(returns) == 0:
        return np.nan
    trailing = pd.Series(returns).rolling(window, min_periods=min(window, len(returns))).mean()
    hit = np.flatnonzero(trailing.to_numpy() >= target)
    return float(hit[0] + 1) if hit.size else np.nan


def summarise_run(curve: pd.DataFrame, method: str, expert: dict[str, float],
                  window: int = 100) -> list[dict]:
    rows = []
    n = len(curve)
    last = max(1, int(np.ceil(0.1 * n)))
    seed = int(curve["seed"].iloc[0])
    for agent, col in AGENT_COLUMNS.items():
        r = curve[col].to_numpy()
        rows.append({
            "method": method, "seed": seed, "agent": agent,
            "final_return": float(r[-last:].mean()),
            "expert_return": expert[agent],
            "episodes_to_90pct": episodes_to_fraction(r, 0.9 * expert[agent], min(window, n)),
            "episodes": n,
        })
    return rows


def expert_returns(selection_csv: str | Path) -> dict[str, float]:
    table = pd.read_csv(selection_csv)
    opt = table[table.selection == "optimal"]
    return dict(zip(opt.agent, opt.mean_return.astype(float), strict=True))


def write_summary(curves: dict[tuple[str, int], str | Path], selection_csv: str | Path,
                  path: str | Path) -> pd.DataFrame:
    """``curves`` maps (method, seed) to a curve.csv."""
    expert = expert_returns(selection_csv)
    rows = []
    for (method, _seed), curve_path in sorted(curves.items()):
        rows += summarise_run(pd.read_csv(curve_path), method, expert)
    frame = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.6g")
    return frame
