"""A synthetic study (10 seeds, 3 expert replicates) whose answers are known: the summary tables
the claims read and the curve / selection files the figures read.

Per-seed values are ``level + spread * offset`` with fixed offsets spread evenly over [-1, 1]
(no randomness), so a test knows each method's mean and IQM and whether two methods overlap.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from auvpaper.config import AGENTS, Roles
from auvpaper.pipeline.study import expert_of

SEEDS = list(range(1, 11))
EXPERT_SEEDS = [0, 1, 2]
METHODS = {
    "magail_optimal": {"kind": "magail", "demos": "optimal", "sampling": "balanced"},
    "magail_suboptimal": {"kind": "magail", "demos": "suboptimal", "sampling": "balanced"},
    "magail_uniform": {"kind": "magail", "demos": "optimal", "sampling": "uniform"},
    "ippo": {"kind": "ippo"},
    "ippo_tuned": {"kind": "ippo"},
    "bc": {"kind": "bc", "demos": "optimal"},
}
ROLES = Roles(imitation_optimal="magail_optimal", imitation_suboptimal="magail_suboptimal",
              baseline="ippo", ablation="magail_uniform", strong_baseline="ippo_tuned",
              cloning="bc")
DEMOS = {m: v["demos"] for m, v in METHODS.items() if "demos" in v}
TASKS = ("original", "continuous", "dense_closure")
EXPERT = {"optimal": (200.0, 190.0), "suboptimal": (180.0, 150.0)}  # leader, follower


def replicate(method: str, seed: int) -> int | None:
    return expert_of(seed, EXPERT_SEEDS) if METHODS[method]["kind"] != "ippo" else None


def offsets(seeds) -> dict[int, float]:
    s = sorted(seeds)
    return dict(zip(s, np.linspace(-1.0, 1.0, len(s)), strict=True))


def selection(replicate_id: int = 0, shift: float = 0.0) -> pd.DataFrame:
    rows = []
    for name, (lead, follow) in EXPERT.items():
        for agent, r in (("leader", lead), ("follower", follow)):
            rows.append({"selection": name, "agent": agent, "checkpoint_episode": 100,
                         "mean_return": r + shift + replicate_id, "std_return": 5.0,
                         "success_rate": 1.0, "target": r, "alone_return": r,
                         "episodes": 200, "greedy": False})
    return pd.DataFrame(rows)


def expert_evaluation(replicate_id: int, returns=(208.0, 198.0), success=1.0,
                      tasks=TASKS) -> pd.DataFrame:
    """An expert replicate's evaluation metrics.csv: per task, returns ``returns`` + the
    replicate id + the task's index (leader, follower) and success ``success`` - 0.1 x index."""
    rows = []
    for j, task in enumerate(tasks):
        rows.append({"method": "expert", "seed": replicate_id, "task": task, "greedy": False,
                     "episodes": 100, "success_rate": success - 0.1 * j,
                     "return_leader": returns[0] + replicate_id + j,
                     "return_follower": returns[1] + replicate_id + j})
    return pd.DataFrame(rows)


def training(final: dict, auc: dict, spread: float = 0.01, seeds=SEEDS,
             per_seed: dict | None = None) -> pd.DataFrame:
    """final / auc: method -> (leader, follower) normalised levels; ``per_seed``:
    (method, seed) -> added to both, to make halves or replicates differ."""
    off = offsets(seeds)
    rows = []
    for m in METHODS:
        for k, agent in enumerate(("leader", "follower")):
            for seed in seeds:
                extra = (per_seed or {}).get((m, seed), 0.0)
                f = final[m][k] + spread * off[seed] + extra
                a = auc[m][k] + spread * off[seed] + extra
                rows.append({"method": m, "seed": seed, "agent": agent,
                             "expert": replicate(m, seed), "final_return": 200.0 * f,
                             "expert_return": 200.0, "normalised_final": f,
                             "auc_normalised": a,
                             "episodes_to_90pct": 3000 * (1 - a) if a < 0.95 else np.nan,
                             "episodes": 3000})
    t = pd.DataFrame(rows)
    t["expert"] = t["expert"].astype("Int64")
    return t


def metrics(success, path, dmin, route, gerr, spread):
    return {"success_rate": success, "path_length_leader": path,
            "min_obstacle_distance_leader": dmin, "mean_route_distance_leader": route,
            "mean_follower_distance_error": gerr, "heading_spread_follower": spread}


def evaluation(values: dict, seeds=SEEDS, jitter: float = 0.002) -> pd.DataFrame:
    """values: (method, task) -> metrics means; each seed moves every metric by jitter*offset."""
    off = offsets(seeds)
    rows = []
    for (m, task), v in values.items():
        for seed in seeds:
            rows.append({"method": m, "seed": seed, "task": task, "greedy": False,
                         "episodes": 100, "expert": replicate(m, seed),
                         **{k: x + jitter * off[seed] for k, x in v.items()}})
    for k in EXPERT_SEEDS:
        for task in TASKS:
            rows.append({"method": "expert", "seed": k, "task": task, "greedy": False,
                         "episodes": 100, "expert": k,
                         **metrics(1.0, 140.0, 5.0, 1.5, 0.5, 0.15)})
    return pd.DataFrame(rows)


DELAY_EPISODES = 20  # per delay and seed: enough that 20/20 in every seed shows > 95 %


def delays(errors: list[float], success: float = 1.0, seeds=SEEDS) -> pd.DataFrame:
    off = offsets(seeds)
    rows = []
    for d, err in zip((0.0, 0.2, 0.6, 1.0), errors, strict=True):
        for seed in seeds:
            for e in range(DELAY_EPISODES):
                rows.append({"delay_s": d, "seed": seed, "episode": e,
                             "success": e < DELAY_EPISODES * success, "length": 300,
                             "mean_tracking_error": err + 0.001 * off[seed],
                             "return_follower": 180.0, "greedy": False})
    return pd.DataFrame(rows)


def scenario(paper_like: bool = True, seeds=SEEDS):
    """Tables where every claim holds clearly (paper_like) or most are clearly contradicted."""
    if paper_like:
        final = {"magail_optimal": (0.95, 0.95), "magail_suboptimal": (0.85, 0.75),
                 "magail_uniform": (0.95, 0.95), "ippo": (0.80, 0.76),
                 "ippo_tuned": (0.9, 0.9), "bc": (0.5, 0.5)}
        auc = {"magail_optimal": (0.8, 0.8), "magail_suboptimal": (0.7, 0.6),
               "magail_uniform": (0.6, 0.6), "ippo": (0.5, 0.5), "ippo_tuned": (0.7, 0.7),
               "bc": (0.4, 0.4)}
    else:
        final = {"magail_optimal": (0.8, 0.8), "magail_suboptimal": (0.85, 0.75),
                 "magail_uniform": (0.8, 0.8), "ippo": (0.95, 0.95), "ippo_tuned": (0.9, 0.9),
                 "bc": (0.5, 0.5)}
        auc = {"magail_optimal": (0.5, 0.5), "magail_suboptimal": (0.5, 0.5),
               "magail_uniform": (0.5, 0.5), "ippo": (0.8, 0.8), "ippo_tuned": (0.7, 0.7),
               "bc": (0.4, 0.4)}
    ev = {}
    for task in TASKS:
        dense = task == "dense_closure"
        ev["magail_optimal", task] = metrics(0.97 if dense else 0.99, 140.0, 6.0, 2.0, 1.0, 0.2)
        if paper_like:
            ev["ippo", task] = metrics(0.45 if dense else 0.99, 150.0, 8.0, 4.0, 1.0, 0.1)
        else:
            ev["ippo", task] = metrics(0.85 if dense else 0.80, 130.0, 5.0, 1.0, 1.0, 0.3)
    errors = [0.05, 0.06, 0.07, 0.08] if paper_like else [0.08, 0.07, 0.06, 0.05]
    sel = {k: selection(k) for k in EXPERT_SEEDS}
    return (training(final, auc, seeds=seeds), evaluation(ev, seeds=seeds),
            delays(errors, seeds=seeds), sel)


# ---------------------------------------------------------------- files for the figures


def curve(method: str, seed: int, n: int = 600, level: float = 180.0,
          tau: float = 150.0) -> pd.DataFrame:
    rng = np.random.default_rng([seed, sum(map(ord, method))])
    ep = np.arange(1, n + 1)
    base = -150 + (level + 150) * (1 - np.exp(-ep / tau))
    return pd.DataFrame({"run": method, "seed": seed, "episode": ep, "env_steps": ep * 300,
                         "wall_s": ep * 0.1, "return_leader": base + rng.normal(0, 25, n),
                         "return_follower": base - 15 + rng.normal(0, 25, n), "length": 300,
                         "success": True})


LEVELS = {"magail_optimal": (185.0, 120.0), "magail_suboptimal": (165.0, 200.0),
          "magail_uniform": (180.0, 200.0), "ippo": (150.0, 350.0),
          "ippo_tuned": (175.0, 250.0), "bc": (120.0, 1.0)}


def write_files(root: Path) -> dict:
    """curve.csv of every (method, seed), selection.csv per replicate, and the summary tables
    (training via the package's own ``write_summary``); returns their paths."""
    from auvpaper.eval.summary import write_summary

    root = Path(root)
    curves, selections = {}, {}
    for m, (level, tau) in LEVELS.items():
        for seed in SEEDS:
            p = root / "runs" / m / f"seed{seed}" / "curve.csv"
            p.parent.mkdir(parents=True, exist_ok=True)
            n = 20 if m == "bc" else 600
            curve(m, seed, n, level, tau).to_csv(p, index=False)
            curves[m, seed] = p
    for k in EXPERT_SEEDS:
        p = root / "experts" / f"e{k}" / "selection.csv"
        p.parent.mkdir(parents=True, exist_ok=True)
        selection(k, shift=-2.0 * k).to_csv(p, index=False)
        selections[k] = p
    experts = {key: replicate(*key) for key in curves}
    training_csv = root / "summary" / "training.csv"
    write_summary(curves, selections, experts, training_csv, AGENTS,
                  {(m, s): expert_of(s, EXPERT_SEEDS) for m, s in curves})
    _, ev, dl, _ = scenario(True)
    evaluation_csv = root / "eval" / "summary.csv"
    evaluation_csv.parent.mkdir(parents=True, exist_ok=True)
    ev.to_csv(evaluation_csv, index=False)
    delays_csv = root / "delay" / "episodes.csv"
    delays_csv.parent.mkdir(parents=True, exist_ok=True)
    dl.to_csv(delays_csv, index=False)
    return {"curves": curves, "selections": selections, "training": training_csv,
            "evaluation": evaluation_csv, "delays": delays_csv}
