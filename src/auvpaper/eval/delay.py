"""Communication-delay sweep (SPEC §6, Fig 14): the follower sees the leader's position delayed.

For each delay, the same episodes (``delay_sweep.seed``) are run with each seed's final policy.
The tracking error e_t (Eq. 22, from the true positions) is recorded at every control step.
Outputs: one row per episode (``episodes.csv``) and the per-step mean and quartiles over all
episodes and seeds (``steps.csv``), plus the per-step series of the documented example episode
(episode 0 of the first seed) in ``example.csv``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.eval.rollout import rollout
from auvpaper.io import atomic_path
from auvpaper.rl.networks import ActorCritic


def delay_sweep(config: Config, models: dict[int, ActorCritic], out_dir: str | Path) -> dict:
    d = config.delay_sweep
    greedy = config.evaluation.greedy
    period = config.sim.control_period_s
    episode_rows, step_rows, example_rows = [], [], []
    first_seed = min(models)
    for delay in d.delays:
        series = []
        for seed, model in sorted(models.items()):
            for e in rollout(config, model, d.episodes, d.seed, greedy, delay_s=delay,
                             record=True):
                err = e.trace["tracking_error"]
                series.append(err)
                episode_rows.append({"delay_s": delay, "seed": seed, "episode": e.index,
                                     "success": e.success, "length": e.length,
                                     "mean_tracking_error": float(err[1:].mean()),
                                     "return_follower": float(e.returns[1]), "greedy": greedy})
                if seed == first_seed and e.index == 0:
                    example_rows += [{"delay_s": delay, "step": k, "time_s": k * period,
                                      "tracking_error": float(v)} for k, v in enumerate(err)]
        longest = max(len(s) for s in series)
        padded = np.full((len(series), longest), np.nan)
        for i, s in enumerate(series):
            padded[i, : len(s)] = s
        for k in range(longest):
            col = padded[:, k][~np.isnan(padded[:, k])]
            step_rows.append({"delay_s": delay, "step": k, "time_s": k * period,
                              "mean": col.mean(), "q25": np.quantile(col, 0.25),
                              "q75": np.quantile(col, 0.75), "episodes": len(col)})
    out = Path(out_dir)
    frames = {"episodes": pd.DataFrame(episode_rows), "steps": pd.DataFrame(step_rows),
              "example": pd.DataFrame(example_rows)}
    for name, frame in frames.items():
        with atomic_path(out / f"{name}.csv") as tmp:
            frame.to_csv(tmp, index=False, float_format="%.6g")
    return frames
