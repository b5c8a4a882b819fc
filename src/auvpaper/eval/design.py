"""The study's design from its measured costs (docs/evaluation.md, "The design").

For K experts with n imitation seeds each, the variance of an imitation method's mean is
sigma_b^2 / K + sigma_w^2 / (K n) and the study costs K c_expert + K n c_seed, with c_expert one
expert replicate (its training, selection and demonstrations) and c_seed one seed of every
imitation method (training and evaluation). The n that minimises the variance for a given
cost is n* = sqrt(c_expert sigma_w^2 / (c_seed sigma_b^2)) (the classic two-stage sampling
optimum, Cochran, *Sampling techniques*, §10.6). The costs come from a run's benchmark files
(``auvpaper.bench.collect``: CPU seconds per job, which other load on the machine does not
inflate as it does wall time).
"""

from __future__ import annotations

import math
import re

import pandas as pd

EXPERT_RULES = ("train_expert", "select_experts", "export_demos")
_SEEDS = re.compile(r"^(?P<method>.+)_seeds(?P<first>\d+)-(?P<last>\d+)$")


def _method_runs(job: str) -> tuple[str, int] | None:
    """(method, runs) of a ``{rule}/{method}_seeds{a}-{b}`` job, None for others."""
    name = job.split("/", 1)[-1]
    m = _SEEDS.match(name)
    return None if m is None else (m["method"], int(m["last"]) - int(m["first"]) + 1)


def stage_costs(jobs: pd.DataFrame, experts: int, imitation: list[str]) -> dict:
    """CPU seconds of one expert replicate and of one seed of every ``imitation`` method
    (training and evaluation jobs), from a run's benchmark rows (``job``, ``rule``, ``cpu_s``,
    ``wall_s``)."""
    expert = jobs[jobs.rule.isin(EXPERT_RULES)]
    cpu_runs: dict[tuple[str, str], list[float]] = {}  # (method, rule) -> [cpu s, runs]
    for job, rule, cpu in zip(jobs.job, jobs.rule, jobs.cpu_s, strict=True):
        parsed = _method_runs(job)
        if rule in ("train", "evaluate") and parsed and parsed[0] in imitation:
            total = cpu_runs.setdefault((parsed[0], rule), [0.0, 0])
            total[0] += cpu
            total[1] += parsed[1]
    per_method: dict[str, float] = {}
    for (method, _), (cpu, runs) in cpu_runs.items():
        per_method[method] = per_method.get(method, 0.0) + cpu / runs
    missing = [m for m in imitation if m not in per_method]
    if missing or expert.empty:
        raise ValueError(f"the benchmark files hold no jobs of "
                         f"{missing or list(EXPERT_RULES)}: run the default pipeline first")
    return {"c_expert": float(expert.cpu_s.sum()) / experts,
            "c_seed": sum(per_method.values()), "per_method": per_method,
            "experts_cpu": float(expert.cpu_s.sum()),
            "by_rule": {r: float(expert[expert.rule == r].cpu_s.sum()) for r in EXPERT_RULES}}


def optimal_seeds_per_expert(c_expert: float, c_seed: float, ratio: float) -> float:
    """n* for sigma_between / sigma_within = ``ratio`` (> 0)."""
    if ratio <= 0:
        raise ValueError(f"between / within spread ratio must be > 0, got {ratio}")
    return math.sqrt(c_expert / c_seed) / ratio


def variance_of_mean(experts: int, seeds_per_expert: float, between: float,
                     within: float) -> float:
    """sigma_b^2 / K + sigma_w^2 / (K n)."""
    return between ** 2 / experts + within ** 2 / (experts * seeds_per_expert)


def variance_components(values, groups) -> tuple[float, float]:
    """(sigma_between, sigma_within) of ``values`` nested in ``groups`` by one-way
    random-effects ANOVA (method of moments, n0 for unequal groups; Searle, Casella and McCulloch,
    *Variance components*, §3.5): sigma_w^2 = MS_within, sigma_b^2 = max(0, (MS_between -
    MS_within) / n0). Needs at least two groups and a group with two values."""
    v = pd.Series(values, dtype=float).reset_index(drop=True)
    g = pd.Series(groups).reset_index(drop=True)
    sizes = v.groupby(g).size()
    k, n = len(sizes), len(v)
    if k < 2 or n <= k:
        raise ValueError(f"variance components need two groups and a group of two values: "
                         f"{k} groups, {n} values")
    means = v.groupby(g).transform("mean")
    ms_within = float(((v - means) ** 2).sum()) / (n - k)
    ms_between = float((sizes * (v.groupby(g).mean() - v.mean()) ** 2).sum()) / (k - 1)
    n0 = (n - float((sizes ** 2).sum()) / n) / (k - 1)
    return math.sqrt(max(0.0, (ms_between - ms_within) / n0)), math.sqrt(ms_within)
