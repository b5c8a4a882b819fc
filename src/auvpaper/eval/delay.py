"""Communication-delay sweep (SPEC §6, Fig 14): the follower sees the leader's position delayed.

For each delay, the same episodes (``delay_sweep.seed``) are run with each seed's final policy.
The tracking error e_t (Eq. 22, from the true positions) is recorded at every control step.
Three tables (``TABLES``), written to the paths the caller gives (a rule's outputs): one row per
episode (``episodes``), the per-step mean and quartiles over all episodes and seeds (``steps``),
and the per-step series of the documented example episode (episode 0 of the first seed,
``example``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd

from auvpaper.config import Config
from auvpaper.eval.evaluate import mean_tracking_error
from auvpaper.io import write_csv
from auvpaper.rl.actors import Actors
from auvpaper.rl.rollout import rollout

TABLES = ("episodes", "steps", "example")


def delay_sweep(config: Config, models: dict[int, Actors],
                outputs: Mapping[str, str | os.PathLike]) -> dict:
    """Run the sweep with each seed's final policy; write ``outputs[name]`` for every name of
    ``TABLES`` and return the tables by name."""
    missing = [name for name in TABLES if name not in outputs]
    if missing:
        raise ValueError(f"delay_sweep needs an output path for each of {TABLES}; missing "
                         f"{missing}")
    d = config.delay_sweep
    greedy = config.evaluation.greedy
    period = config.sim.control_period_s
    episode_rows, step_rows, example_rows = [], [], []
    first_seed = min(models)
    for delay in d.delays:
        series = []
        for seed, model in sorted(models.items()):
            for e in rollout(config, model, d.episodes, d.seed, greedy, delay_s=delay,
                             record=True, run_seeds=[seed]):
                err = e.trace["tracking_error"][0]
                series.append(err)
                episode_rows.append({"delay_s": delay, "seed": seed, "episode": e.index,
                                     "success": e.success, "length": e.length,
                                     "mean_tracking_error": mean_tracking_error(e),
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
    frames = dict(zip(TABLES, map(pd.DataFrame, (episode_rows, step_rows, example_rows)),
                      strict=True))
    for name, frame in frames.items():
        write_csv(frame, outputs[name])
    return frames
