"""Table 3's cells: the success rate of a method on a task over seeds, with its CI (SPEC §8).

Each seed's rate comes from ``evaluation.episodes`` episodes; the interval is over the study's
units (episodes of one policy are not independent draws of the method): the seeds for IPPO, the
expert replicates for MAGAIL and BC (the summary's ``expert`` column; ``auvpaper.eval.stats``),
with the episodes' binomial noise (a Wilson interval at the design's effective size). The rate
is the mean over seeds, which equals the pooled rate when every seed ran as many episodes.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from auvpaper.eval.stats import Bootstrap, estimate

# Paper Table 3 (Fang et al. 2022, §4.4.3), success rate over 100 episodes, by paper name.
PAPER_TABLE3 = {
    ("original", "MAGAIL"): 1.00, ("original", "IPPO"): 1.00,
    ("continuous", "MAGAIL"): 1.00, ("continuous", "IPPO"): 1.00,
    ("dense_closure", "MAGAIL"): 0.96, ("dense_closure", "IPPO"): 0.43,
}
# the role (config roles) that plays each of the paper's Table 3 columns
PAPER_ALGORITHMS = {"imitation_optimal": "MAGAIL", "baseline": "IPPO"}


def success_values(evaluation: pd.DataFrame, method: str, task: str) -> pd.DataFrame:
    """Per-seed rows (seed, success_rate, episodes) of one method on one task."""
    e = evaluation[(evaluation.method == method) & (evaluation.task == task)]
    return e.sort_values("seed")


def success_cell(evaluation: pd.DataFrame, method: str, task: str,
                 settings: Bootstrap) -> dict:
    """Success rate over seeds (mean, its CI, range) of one Table 3 cell."""
    e = success_values(evaluation, method, task)
    if e.empty:
        raise ValueError(f"evaluation summary has no rows of method {method!r} on task {task!r}")
    est = estimate(e.success_rate, settings, statistic="mean",
                   groups=e["expert"] if "expert" in e else None, episodes=e.episodes)
    return {"success_rate": est.mean, "success_rate_low": est.low, "success_rate_high": est.high,
            "episodes": int(e.episodes.sum()), "success_rate_min": float(e.success_rate.min()),
            "success_rate_max": float(e.success_rate.max()),
            "seeds": " ".join(str(int(s)) for s in e.seed), "n_seeds": int(len(e))}


def paper_rate(task: str, role: str) -> float:
    return PAPER_TABLE3.get((task, PAPER_ALGORITHMS.get(role, "")), np.nan)
