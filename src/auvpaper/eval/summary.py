"""Training summary (``results/summary/training.csv``): one row per (method, seed, agent).

- ``expert``: the expert replicate (an ``experts.seeds`` value) the run learned from; empty for
  IPPO, which learns from no expert.
- ``final_return``: mean evaluation-reward return over the last 10 % of the run's episodes
  (:func:`final_mean`, the one definition of "end of training" used by the summary, Fig 8 and
  the claims).
- ``normaliser``: the expert replicate whose returns normalise the run: its own expert, and for
  a run that learns from none (IPPO) the replicate of its seed's unit (``expert_of``: seed s
  with replicate ``experts.seeds[s % K]``). Dividing by one replicate, not the replicates' mean,
  keeps the normaliser's own spread inside the study's units: the intervals then cover it,
  and a paired difference of seed s (MAGAIL - IPPO) is (M_s - I_s) / E_s.
- ``expert_return``: the optimal return for that agent in the normaliser's ``selection.csv``.
- ``normalised_final``: ``final_return / expert_return`` (as the ``imitation`` benchmark
  normalises by the expert).
- ``auc_normalised``: the normalised area under the learning curve over the budget: the mean
  over all the run's episodes of ``return / expert_return`` (1 = at the expert from the first
  episode). It does not depend on a threshold, unlike ``episodes_to_90pct``.
- ``episodes_to_90pct``: the first episode at which the mean over the trailing ``window``
  episodes reaches 90 % of ``expert_return`` (empty if never).

The three are fractions of the expert's return, defined only where it is positive (``of_expert``):
for an expert return at or below zero (the 3-D study's failing experts) they are empty, and the
claims leave those runs out instead of judging a ratio whose sign is flipped.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.io import write_csv
from auvpaper.pipeline.study import expert_of, run_expert, run_of

SUMMARY_COLUMNS = ["method", "seed", "agent", "expert", "normaliser", "final_return",
                   "expert_return",
                   "normalised_final", "auc_normalised", "episodes_to_90pct", "episodes"]
FINAL_FRACTION = 0.1  # "final" = the last 10 % of a run's episodes


def final_count(n: int) -> int:
    """How many of ``n`` episodes make the last 10 % of training (at least one)."""
    return max(1, int(np.ceil(FINAL_FRACTION * n)))


def final_mean(returns) -> float:
    """Mean of the last 10 % of a run's per-episode values."""
    r = np.asarray(returns, dtype=float)
    if r.size == 0:
        raise ValueError("a learning curve without episodes has no final return")
    return float(r[-final_count(r.size):].mean())


def episodes_to_fraction(returns: np.ndarray, target: float, window: int) -> float:
    """First 1-based episode where the trailing mean over ``window`` episodes >= target."""
    if len(returns) == 0:
        return np.nan
    trailing = pd.Series(returns).rolling(window, min_periods=min(window, len(returns))).mean()
    hit = np.flatnonzero(trailing.to_numpy() >= target)
    return float(hit[0] + 1) if hit.size else np.nan


def of_expert(returns, expert_return: float):
    """``returns`` as a fraction of an expert's return: defined only for a positive expert
    return (divided by zero or a negative return the fraction is meaningless or flips its
    sign: the 3-D study's failing experts), else NaN."""
    returns = np.asarray(returns, dtype=float)
    return returns / expert_return if expert_return > 0 else np.full_like(returns, np.nan)


def summarise_run(curve: pd.DataFrame, method: str, expert: dict[str, float],
                  replicate: int | None, window: int = 100,
                  normaliser: int | None = None) -> list[dict]:
    """Rows of one run; ``expert`` holds the agents' optimal expert returns to normalise by
    (its keys are the agents, in the formation's order), those of replicate ``normaliser``
    (default: ``replicate``, the run's own expert)."""
    normaliser = replicate if normaliser is None else normaliser
    rows = []
    n = len(curve)
    seed = int(curve["seed"].iloc[0])
    for agent in expert:
        r = curve[f"return_{agent}"].to_numpy(dtype=float)
        final = final_mean(r)
        rows.append({
            "method": method, "seed": seed, "agent": agent,
            "expert": pd.NA if replicate is None else int(replicate),
            "normaliser": pd.NA if normaliser is None else int(normaliser),
            "final_return": final,
            "expert_return": expert[agent],
            "normalised_final": float(of_expert(final, expert[agent])),
            "auc_normalised": float(np.mean(of_expert(r, expert[agent]))),
            "episodes_to_90pct": (episodes_to_fraction(r, 0.9 * expert[agent], min(window, n))
                                  if expert[agent] > 0 else np.nan),
            "episodes": n,
        })
    return rows


def expert_returns(selection_csv: str | Path,
                   agents: tuple[str, ...]) -> dict[str, float]:
    """Optimal expert return per agent (in ``agents`` order) of one replicate's
    ``selection.csv``."""
    table = pd.read_csv(selection_csv)
    opt = table[table.selection == "optimal"]
    if sorted(opt.agent) != sorted(agents):
        raise ValueError(f"{selection_csv}: needs one optimal row per agent {list(agents)}")
    by_agent = dict(zip(opt.agent, opt.mean_return.astype(float), strict=True))
    return {a: by_agent[a] for a in agents}


def normalised_units(training: pd.DataFrame) -> pd.Series:
    """The unit of each row's normalised scores: the replicate that normalises it
    (``normaliser``; a summary written before that column: the run's expert, NaN for IPPO)."""
    return training["normaliser" if "normaliser" in training else "expert"]


def write_summary(curves: Mapping[tuple[str, int], str | Path],
                  selections: Mapping[int, str | Path],
                  expert_of: Mapping[tuple[str, int], int | None],
                  path: str | Path, agents: tuple[str, ...],
                  normaliser_of: Mapping[tuple[str, int], int]) -> pd.DataFrame:
    """``curves``: (method, seed) -> curve.csv; ``selections``: replicate -> selection.csv;
    ``expert_of``: (method, seed) -> the replicate the run learned from (None: no expert);
    ``normaliser_of``: (method, seed) -> the replicate whose returns normalise it."""
    experts = {k: expert_returns(p, agents) for k, p in selections.items()}
    if not experts:
        raise ValueError("no expert selection given: the summary normalises by the experts")
    rows = []
    for key, curve_path in sorted(curves.items()):
        replicate, normaliser = expert_of[key], normaliser_of[key]
        for role, k in (("learned from", replicate), ("is normalised by", normaliser)):
            if k is not None and k not in experts:
                raise ValueError(f"run {key} {role} expert replicate {k}, which has no "
                                 f"selection.csv (replicates: {sorted(experts)})")
        rows += summarise_run(pd.read_csv(curve_path), key[0], experts[normaliser], replicate,
                              normaliser=normaliser)
    frame = pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
    frame["expert"] = frame["expert"].astype("Int64")
    frame["normaliser"] = frame["normaliser"].astype("Int64")
    write_csv(frame, path)
    return frame


def write_training_summary(config: Config, curves: list, selections: list,
                           path: str | Path) -> pd.DataFrame:
    """The training summary from every run's curve.csv (each in its run folder, which names its
    method and seed: ``auvpaper.pipeline.study.run_of``) and every expert replicate's
    selection.csv (in ``experts.seeds`` order); each run normalised by the replicate it
    learnt from."""
    runs = {run_of(f): f for f in curves}
    return write_summary(runs, dict(zip(config.experts.seeds, selections, strict=True)),
                         {key: run_expert(config, *key) for key in runs}, path, config.agents,
                         {key: expert_of(key[1], config.experts.seeds) for key in runs})
