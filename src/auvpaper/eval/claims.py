"""The claims table (SPEC §11): each paper claim, the statistic we measured with its interval
over seeds, a verdict, and a replication check.

A claim has *parts*, each one statistic with the region where the claim holds:
- a comparison of two methods: the difference of their statistic over seeds (IQM by default,
  config ``claims.statistic``) must be > 0 (or < 0 where smaller is better); the probability of
  improvement is reported beside it;
- an equivalence ("comparable"): the difference lies within +- ``comparable_margin``;
- a threshold: a method's statistic above or below a config value (``claims`` section).
Every part has a 95 % bootstrap CI over seeds (:mod:`auvpaper.eval.stats`). A part *holds*
when its CI lies inside its region, is *contradicted* when its CI lies wholly outside, else is
*open*. A claim is ``supported`` when every part holds, ``not supported`` when some part is
contradicted, else ``inconclusive``; then the table gives the CI half-width of the open parts,
the difference the study could have detected.

Replication check (Henderson et al. 2018): every claim is judged again on the first and the
second half of the sorted seeds, and on the runs of each expert replicate (IPPO runs, which
have no expert, are kept whole). A verdict is ``stable`` when neither half contradicts the whole:
no half's CI lies on the other side of a part's region from the whole's point estimate, and both
halves' point estimates lie on the whole's side. ``replicates_agree`` applies the same test to
the expert replicates.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
import scipy.stats

from auvpaper.config import AGENTS, Bootstrap, Thresholds  # config key claims
from auvpaper.eval.experts import experts_markdown
from auvpaper.eval.stats import Estimate, Interval, difference, estimate
from auvpaper.eval.stats import probability_of_improvement as p_improvement
from auvpaper.eval.table3 import paper_rate, success_values
from auvpaper.roles import Roles

SUPPORTED, NOT_SUPPORTED, INCONCLUSIVE = "supported", "not supported", "inconclusive"
RESULTS = {1: "holds", -1: "contradicted", 0: "open"}  # of one part
CLAIM_COLUMNS = ["claim", "statement", "statistic", "ours", "ci", "p_improvement", "detectable",
                 "paper", "verdict", "seeds", "first_half", "verdict_first_half", "second_half",
                 "verdict_second_half", "stable", "replicates", "replicates_agree"]
PART_COLUMNS = ["subset", "claim", "part", "unit", "method_a", "method_b", "n_a", "n_b",
                "mean_a", "iqm_a", "mean_b", "iqm_b", "point", "low", "high", "lower", "upper",
                "p_improvement", "p_low", "p_high", "result", "values_a", "values_b"]
EXPERT_METHOD = "expert"  # evaluation rows of the experts themselves
TASK_ORDER = ("original", "continuous", "dense_closure")


def thresholds_from_config(claims: Mapping[str, Any]) -> Thresholds:
    """Build :class:`Thresholds` from config ``claims`` (validated by the schema)."""
    c = dict(claims)
    boot = Bootstrap(**c.pop("bootstrap", {}))
    return Thresholds(bootstrap=boot, **c)


@dataclass(frozen=True)
class Part:
    """One statistic of a claim with its CI and the region (lower, upper) where the claim
    holds; for comparisons ``a`` and ``b`` are the two methods, for thresholds ``b`` is None."""

    name: str
    unit: str
    a: Estimate
    b: Estimate | None
    value: Interval
    lower: float
    upper: float
    method_a: str = ""
    method_b: str = ""
    p: Interval | None = None
    values_a: tuple = ()
    values_b: tuple = ()

    @property
    def result(self) -> int:
        """+1 the CI lies inside the region, -1 wholly outside, 0 open (or no CI)."""
        lo, hi = self.value.low, self.value.high
        if not (np.isfinite(lo) and np.isfinite(hi)):
            return 0
        if self.lower < lo and hi < self.upper:
            return 1
        if hi < self.lower or lo > self.upper:
            return -1
        return 0

    @property
    def side(self) -> int:
        """+1 when the point estimate lies inside the region, else -1."""
        return 1 if self.lower < self.value.point < self.upper else -1


def combine(results: list[int]) -> str:
    if any(r < 0 for r in results):
        return NOT_SUPPORTED
    if results and all(r > 0 for r in results):
        return SUPPORTED
    return INCONCLUSIVE


def contradicts(whole: list[Part], sub: list[Part]) -> bool:
    """Does ``sub`` (a half, a replicate) contradict ``whole``: a CI on the other side of a
    part's region from the whole's point estimate, or a point estimate on the other side?
    A subset without values for a part (no seed left) cannot confirm it and counts as
    contradicting."""
    for w, s in zip(whole, sub, strict=True):
        if not np.isfinite(s.value.point) or s.side != w.side or s.result == -w.side:
            return True
    return False


@dataclass
class Study:
    """The pipeline's tables, the roles and the thresholds; :meth:`subset` keeps some seeds or
    one expert replicate."""

    training: pd.DataFrame    # results/summary/training.csv
    evaluation: pd.DataFrame  # results/eval/summary.csv
    delays: pd.DataFrame      # results/delay/episodes.csv
    selections: dict[int, pd.DataFrame]  # replicate -> its selection.csv
    roles: Roles
    demos: dict[str, str]     # imitation method -> "optimal" | "suboptimal" (config methods)
    delay_method: str         # config delay_sweep.method
    thresholds: Thresholds

    def __post_init__(self):
        # what the claims' parts range over is fixed by the whole study, not by a subset
        self.tasks = [t for t in TASK_ORDER if t in set(self.evaluation.task)]
        self.delay_values = sorted(float(d) for d in self.delays.delay_s.unique())
        experts = self.training[["method", "seed", "expert"]].drop_duplicates(["method", "seed"])
        self.evaluation = _with_expert(self.evaluation, experts, "evaluation summary")
        d = self.delays.assign(method=self.delay_method)
        self.delays = _with_expert(d, experts, "delay episodes")

    def seeds(self) -> list[int]:
        return sorted(int(s) for s in self.training.seed.unique())

    def replicates(self) -> list[int]:
        return sorted(int(k) for k in self.training.expert.dropna().unique())

    def subset(self, seeds: list[int] | None = None, replicate: int | None = None) -> Study:
        def keep(t: pd.DataFrame) -> pd.DataFrame:
            m = pd.Series(True, index=t.index)
            if seeds is not None:
                m &= t.seed.isin(seeds) | (t.method == EXPERT_METHOD)
            if replicate is not None:
                m &= t.expert.isna() | (t.expert == replicate)
            return t[m]

        out = copy.copy(self)  # the tables already carry the expert column
        out.training, out.evaluation, out.delays = (keep(t) for t in
                                                    (self.training, self.evaluation, self.delays))
        if replicate is not None:
            out.selections = {replicate: self.selections[replicate]}
        return out


def _with_expert(table: pd.DataFrame, experts: pd.DataFrame, what: str) -> pd.DataFrame:
    """``table`` with the expert replicate of each (method, seed) from the training summary;
    an ``expert`` column already there must agree with it."""
    t = table.copy()
    t["seed"] = pd.to_numeric(t["seed"], errors="coerce").astype(float)
    experts = experts.assign(seed=experts.seed.astype(float))
    merged = t.drop(columns=["expert"], errors="ignore").merge(
        experts.rename(columns={"expert": "_expert"}), on=["method", "seed"], how="left")
    if "expert" in t.columns:
        given = pd.to_numeric(t["expert"], errors="coerce").to_numpy()
        ours = merged["_expert"].astype("Float64").to_numpy(dtype=float, na_value=np.nan)
        runs = (t.method != EXPERT_METHOD).to_numpy()
        bad = runs & ~((np.isnan(given) & np.isnan(ours)) | (given == ours))
        if bad.any():
            j = int(np.flatnonzero(bad)[0])
            r = t.iloc[j]
            raise ValueError(f"{what}: run {r.method} seed {int(r.seed)} names expert replicate "
                             f"{int(given[j])}, the training summary {ours[j]:g}")
    merged = merged.rename(columns={"_expert": "expert"})
    if "expert" in t.columns:  # keep the experts' own rows' replicate (their seed)
        merged.loc[merged.method == EXPERT_METHOD, "expert"] = t.loc[
            t.method == EXPERT_METHOD, "expert"].to_numpy()
    return merged


# ---------------------------------------------------------------- per-seed values of a study


def _runs(s: Study, method: str, agent: str) -> pd.DataFrame:
    t = s.training
    return t[(t.method == method) & (t.agent == agent)].sort_values("seed")


def _training(s: Study, method: str, agent: str, column: str) -> pd.DataFrame:
    r = _runs(s, method, agent)
    return pd.DataFrame({"seed": r.seed, "value": r[column].astype(float)})


def _to_demos(s: Study, method: str, agent: str) -> pd.DataFrame:
    """Final return / the return of the expert whose demonstrations the run learned from."""
    r = _runs(s, method, agent)
    which = s.demos[method]
    ref = [float(sel[(sel.selection == which) & (sel.agent == agent)].mean_return.iloc[0])
           for sel in (s.selections[int(k)] for k in r.expert)]
    return pd.DataFrame({"seed": r.seed, "value": r.final_return.to_numpy(float) / ref})


def _to_90(s: Study, method: str, agent: str) -> pd.DataFrame:
    """Episodes to 90 %; a run that never got there counts as its budget + 1."""
    r = _runs(s, method, agent)
    v = np.where(r.episodes_to_90pct.isna(), r.episodes + 1, r.episodes_to_90pct)
    return pd.DataFrame({"seed": r.seed, "value": v.astype(float)})


def _eval(s: Study, method: str, task: str, column: str) -> pd.DataFrame:
    e = s.evaluation
    e = e[(e.method == method) & (e.task == task)].sort_values("seed")
    return pd.DataFrame({"seed": e.seed, "value": e[column].astype(float)})


def delay_slopes(delays: pd.DataFrame) -> pd.DataFrame:
    """C10's statistic, per seed (columns ``seed``, ``value``): the least-squares slope of the
    mean tracking error e_t (Eq. 22, dimensionless) against the delay (s), so in 1/s; NaN for a
    seed swept at one delay only. ``delays``: results/delay/episodes.csv (``seed``,
    ``delay_s``, ``mean_tracking_error`` per episode). Fig 14 (c) draws these values."""
    d = delays.groupby(["seed", "delay_s"]).mean_tracking_error.mean().reset_index()
    rows = []
    for seed, g in d.groupby("seed"):
        slope = (scipy.stats.linregress(g.delay_s, g.mean_tracking_error).slope
                 if g.delay_s.nunique() > 1 else np.nan)
        rows.append({"seed": seed, "value": slope})
    return pd.DataFrame(rows, columns=["seed", "value"])


def _delay_success(s: Study, delay: float) -> pd.DataFrame:
    d = s.delays[s.delays.delay_s == delay]
    g = d.groupby("seed").success.mean().reset_index()
    return pd.DataFrame({"seed": g.seed, "value": g.success.astype(float)})


# ---------------------------------------------------------------- parts


def compare(s: Study, name: str, unit: str, a: str, b: str,
            values: Callable[[str], pd.DataFrame], larger_is_better: bool = True) -> Part:
    """Method ``a`` better than ``b``: their difference (a - b) > 0, or < 0 if smaller wins."""
    th = s.thresholds
    va, vb = values(a), values(b)
    sign = 1.0 if larger_is_better else -1.0
    p = p_improvement(sign * va.value, sign * vb.value, th.bootstrap)
    lower, upper = (0.0, np.inf) if larger_is_better else (-np.inf, 0.0)
    return Part(name, unit, estimate(va.value, th.bootstrap, th.statistic),
                estimate(vb.value, th.bootstrap, th.statistic),
                difference(va.value, vb.value, th.bootstrap, th.statistic), lower, upper,
                a, b, p, tuple(va.value), tuple(vb.value))


def comparable(s: Study, name: str, unit: str, a: str, b: str,
               values: Callable[[str], pd.DataFrame], margin: float) -> Part:
    """``a`` and ``b`` comparable: their difference within +- ``margin``."""
    part = compare(s, name, unit, a, b, values)
    return replace(part, lower=-margin, upper=margin)


def threshold(s: Study, name: str, unit: str, method: str, values: pd.DataFrame,
              lower: float = -np.inf, upper: float = np.inf, statistic: str | None = None) -> Part:
    """A method's statistic over seeds inside (lower, upper)."""
    th = s.thresholds
    est = estimate(values.value, th.bootstrap, statistic or th.statistic)
    return Part(name, unit, est, None, Interval(est.point, est.low, est.high), lower, upper,
                method, "", None, tuple(values.value))


# ---------------------------------------------------------------- the claims


@dataclass(frozen=True)
class Claim:
    claim: str
    statement: str
    statistic: str
    paper: str
    parts: Callable[[Study], list[Part]]
    note: Callable[[Study], str] | None = None  # extra text for "ours" (not judged)


def _learning(s: Study, a: str, agent: str) -> list[Part]:
    b = s.roles.baseline
    return [
        compare(s, f"{agent} normalised AUC", "", a, b,
                lambda m: _training(s, m, agent, "auc_normalised")),
        compare(s, f"{agent} normalised final return", "", a, b,
                lambda m: _training(s, m, agent, "normalised_final")),
    ]


def _to_90_text(s: Study, methods: list[str], agents=AGENTS) -> str:
    parts = []
    for agent in agents:
        for m in methods:
            r = _runs(s, m, agent)
            never = int(r.episodes_to_90pct.isna().sum())
            if len(r) == 0:
                continue
            if never == len(r):
                text = f"never (> {int(r.episodes.max())})"
            else:
                e = estimate(_to_90(s, m, agent).value, s.thresholds.bootstrap,
                             s.thresholds.statistic)
                text = f"{s.thresholds.statistic} {e.point:.0f}"
                if never:
                    text += f" ({never} of {len(r)} seeds never; counted as budget + 1)"
            parts.append(f"{agent} {m} {text}")
    return "episodes to 90 % (not judged): " + "; ".join(parts)


def _c4(s: Study) -> list[Part]:
    o, u, th = s.roles.imitation_optimal, s.roles.imitation_suboptimal, s.thresholds
    parts = []
    for agent in AGENTS:
        parts.append(compare(s, f"{agent} normalised final return, optimal vs sub-optimal "
                             "demos", "", o, u,
                             lambda m, agent=agent: _training(s, m, agent, "normalised_final")))
    for m in (o, u):
        for agent in AGENTS:
            parts.append(threshold(s, f"{agent} {m} final / its demonstrating expert's return",
                                   "", m, _to_demos(s, m, agent), upper=1 + th.above_expert))
    return parts


def _c5(s: Study) -> list[Part]:
    th, parts = s.thresholds, []
    for m in (s.roles.imitation_optimal, s.roles.baseline):
        parts.append(threshold(s, f"{m} success rate, original", "", m,
                               _eval(s, m, "original", "success_rate"), lower=th.success_rate))
    for m in (s.roles.imitation_optimal, s.roles.baseline):
        parts.append(threshold(s, f"{m} mean |g_F - 15|, original", "m", m,
                               _eval(s, m, "original", "mean_follower_distance_error"),
                               upper=th.follower_distance_error_m))
    return parts


def _lower_eval(s: Study, task: str, column: str, label: str, a: str, b: str) -> Part:
    return compare(s, f"{label}, {task}", "m", a, b, lambda m: _eval(s, m, task, column),
                   larger_is_better=False)


def _c8(s: Study) -> list[Part]:
    th, parts = s.thresholds, []
    for task in s.tasks:
        for role in ("imitation_optimal", "baseline"):
            m = getattr(s.roles, role)
            paper = paper_rate(task, role)
            values = success_values(s.evaluation, m, task)
            parts.append(threshold(s, f"{m} success rate, {task} (paper {100 * paper:.0f} %)", "",
                                   m, pd.DataFrame({"seed": values.seed,
                                                    "value": values.success_rate}),
                                   paper - th.table3_points, paper + th.table3_points,
                                   statistic="mean"))
    return parts


def _c10(s: Study) -> list[Part]:
    m, th = s.delay_method, s.thresholds
    parts = [threshold(s, "slope of mean e_t against delay", "1/s", m, delay_slopes(s.delays),
                       lower=0.0)]
    for delay in s.delay_values:
        parts.append(threshold(s, f"success rate at {delay:g} s delay", "", m,
                               _delay_success(s, delay), lower=th.success_rate))
    return parts


def _c11(s: Study) -> list[Part]:
    o, a = s.roles.imitation_optimal, s.roles.ablation
    return [compare(s, f"{agent} normalised AUC, balanced vs uniform sampling", "", o, a,
                    lambda m, agent=agent: _training(s, m, agent, "auc_normalised"))
            for agent in AGENTS]


LEARNING_STAT = ("normalised AUC (mean over the budget of return / expert return) and "
                 "normalised final return (last 10 % of training / expert return), per seed")
CLAIMS = [
    Claim("C1", "With optimal demonstrations, MAGAIL's leader learns faster and ends higher than "
          "IPPO's (Fig 8).", LEARNING_STAT, "MAGAIL above IPPO throughout (Fig 8a)",
          lambda s: _learning(s, s.roles.imitation_optimal, "leader"),
          lambda s: _to_90_text(s, [s.roles.imitation_optimal, s.roles.baseline], ["leader"])),
    Claim("C2", "The same for the follower (Fig 8).", LEARNING_STAT,
          "MAGAIL above IPPO throughout (Fig 8b)",
          lambda s: _learning(s, s.roles.imitation_optimal, "follower"),
          lambda s: _to_90_text(s, [s.roles.imitation_optimal, s.roles.baseline], ["follower"])),
    Claim("C3", "With sub-optimal demonstrations MAGAIL's leader learns faster and better than "
          "IPPO; its follower is comparable to IPPO (Fig 8).",
          LEARNING_STAT + "; follower comparable = normalised final returns within the margin",
          "sub-optimal MAGAIL leader above IPPO; follower similar (Fig 8)",
          lambda s: _learning(s, s.roles.imitation_suboptimal, "leader") + [comparable(
              s, "follower normalised final return (comparable)", "", s.roles.imitation_suboptimal,
              s.roles.baseline, lambda m: _training(s, m, "follower", "normalised_final"),
              s.thresholds.comparable_margin)],
          lambda s: _to_90_text(s, [s.roles.imitation_suboptimal, s.roles.baseline],
                                ["leader"])),
    Claim("C4", "MAGAIL is bounded by its demonstrations: MAGAIL-optimal ends above "
          "MAGAIL-suboptimal, and neither ends far above its expert's return.",
          "normalised final returns; final return / the demonstrating expert's return (its own "
          "replicate's optimal or sub-optimal pair)",
          "optimal above sub-optimal, both below their experts (Fig 8)", _c4),
    Claim("C5", "Both methods complete the original task; the follower keeps about 15 m from the "
          "leader (Fig 9/10).", "success rate (evaluation episodes per seed); mean |g_F - 15| "
          "(m), per seed", "both complete; ~15 m kept", _c5),
    Claim("C6", "MAGAIL passes obstacles closer than IPPO and its trajectories are shorter "
          "(Fig 9/10, original task).", "leader's closest sensed obstacle (m) and path length "
          "(m), episode means per seed", "closer and shorter (Fig 9c, 10)",
          lambda s: [_lower_eval(s, "original", "min_obstacle_distance_leader",
                                 "leader closest obstacle", s.roles.imitation_optimal,
                                 s.roles.baseline),
                     _lower_eval(s, "original", "path_length_leader", "leader path length",
                                 s.roles.imitation_optimal, s.roles.baseline)]),
    Claim("C7", "IPPO's follower heading deviation fluctuates less than MAGAIL's (Fig 9).",
          "standard deviation of a_F within an episode (rad), episode mean per seed",
          "IPPO smoother (Fig 9e)",
          lambda s: [compare(s, "follower heading spread, original", "rad", s.roles.baseline,
                             s.roles.imitation_optimal,
                             lambda m: _eval(s, m, "original", "heading_spread_follower"),
                             larger_is_better=False)]),
    Claim("C8", "Success rates 100/100, 100/100, 96/43 % (MAGAIL/IPPO) in the original, "
          "continuous and dense-closure tasks (Table 3).",
          "success rate, mean over seeds (Table 3); a cell agrees when its CI lies within the "
          "paper's rate +- claims.table3_points", "see Table 3", _c8),
    Claim("C9", "In the new tasks MAGAIL's trajectories are shorter and its leader stays closer "
          "to the route (Fig 11-13).", "leader path length and mean g_L (m), per seed",
          "shorter, closer (Fig 11-13)",
          lambda s: [_lower_eval(s, task, col, label, s.roles.imitation_optimal,
                                 s.roles.baseline)
                     for task in ("continuous", "dense_closure")
                     for col, label in (("path_length_leader", "leader path length"),
                                        ("mean_route_distance_leader",
                                         "leader route distance"))]),
    Claim("C10", "The tracking error grows with the communication delay, and the task is still "
          "completed at every delay (Fig 14).", "per seed: least-squares slope of the mean e_t "
          "(Eq. 22) against the delay, and the success rate at each delay",
          "larger error with longer delay; always completed", _c10),
    Claim("C11", "Balanced expert sampling learns faster than uniform sampling (original MAGAIL) "
          "(§3.2).", "normalised AUC per seed", "faster (§3.2, no numbers given)", _c11,
          lambda s: _to_90_text(s, [s.roles.imitation_optimal, s.roles.ablation])),
]


# ---------------------------------------------------------------- tables


def _g(x: float) -> str:
    return "nan" if not np.isfinite(x) else f"{x:.3g}"


def _signed(x: float) -> str:
    return "nan" if not np.isfinite(x) else f"{x:+.3g}"


def _ours(p: Part, statistic: str) -> str:
    unit = f" {p.unit}" if p.unit else ""
    a = f"{_g(p.a.mean)} ({statistic} {_g(p.a.point)})"
    if p.b is None:
        return f"{p.name}: {a}{unit}"
    return f"{p.name}: {p.method_a} {a} vs {p.method_b} {_g(p.b.mean)} ({statistic} " \
           f"{_g(p.b.point)}){unit}"


def _ci(p: Part) -> str:
    what = "difference" if p.b is not None else "value"
    region = (f"> {_g(p.lower)}" if not np.isfinite(p.upper) else
              f"< {_g(p.upper)}" if not np.isfinite(p.lower) else
              f"in ({_g(p.lower)}, {_g(p.upper)})")
    return (f"{p.name}: {what} {_signed(p.value.point)} [{_signed(p.value.low)}, "
            f"{_signed(p.value.high)}] (claim: {region}) {RESULTS[p.result]}")


def judge(study: Study) -> dict[str, list[Part]]:
    """claim -> its parts on ``study``."""
    return {c.claim: c.parts(study) for c in CLAIMS}


def halves(seeds: list[int]) -> tuple[list[int], list[int]]:
    """The sorted seeds split in two (the first half takes the odd one out)."""
    s = sorted(seeds)
    k = (len(s) + 1) // 2
    return s[:k], s[k:]


def _part_rows(subset: str, claim: str, parts: list[Part]) -> list[dict]:
    rows = []
    for p in parts:
        p_imp = p.p or Interval(np.nan, np.nan, np.nan)
        b = p.b or Estimate(point=np.nan, low=np.nan, high=np.nan)
        rows.append({"subset": subset, "claim": claim, "part": p.name, "unit": p.unit,
                     "method_a": p.method_a, "method_b": p.method_b, "n_a": p.a.n, "n_b": b.n,
                     "mean_a": p.a.mean, "iqm_a": p.a.iqm, "mean_b": b.mean, "iqm_b": b.iqm,
                     "point": p.value.point, "low": p.value.low, "high": p.value.high,
                     "lower": p.lower, "upper": p.upper, "p_improvement": p_imp.point,
                     "p_low": p_imp.low, "p_high": p_imp.high, "result": p.result,
                     "values_a": " ".join(f"{v:.6g}" for v in p.values_a),
                     "values_b": " ".join(f"{v:.6g}" for v in p.values_b)})
    return rows


def claims_tables(study: Study) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The claims table (one row per claim) and the parts table (one row per claim part and
    subset: all seeds, each half, each expert replicate)."""
    seeds = study.seeds()
    first, second = halves(seeds)
    whole = judge(study)
    subsets = {"all": whole,
               "first_half": judge(study.subset(seeds=first)),
               "second_half": judge(study.subset(seeds=second))}
    for k in study.replicates():
        subsets[f"e{k}"] = judge(study.subset(replicate=k))
    rows, part_rows = [], []
    for c in CLAIMS:
        parts = whole[c.claim]
        verdict = combine([p.result for p in parts])
        stable = not any(contradicts(parts, subsets[h][c.claim])
                         for h in ("first_half", "second_half"))
        reps = [k for k in subsets if k.startswith("e")]
        agree = not any(contradicts(parts, subsets[k][c.claim]) for k in reps)
        replicate_text = "; ".join(
            f"{k}: {_signed(subsets[k][c.claim][0].value.point)} "
            f"({combine([p.result for p in subsets[k][c.claim]])})" for k in reps)
        open_parts = [p for p in parts if p.result == 0]
        ours = "; ".join(_ours(p, study.thresholds.statistic) for p in parts)
        if c.note is not None:
            ours += "; " + c.note(study)
        rows.append({
            "claim": c.claim, "statement": c.statement, "statistic": c.statistic, "ours": ours,
            "ci": "; ".join(_ci(p) for p in parts),
            "p_improvement": "; ".join(
                f"{p.name}: {_g(p.p.point)} [{_g(p.p.low)}, {_g(p.p.high)}]"
                for p in parts if p.p is not None),
            "detectable": "; ".join(f"{p.name}: +-{_g(p.value.half_width)}"
                                    for p in open_parts),
            "paper": c.paper, "verdict": verdict, "seeds": " ".join(map(str, seeds)),
            "first_half": " ".join(map(str, first)),
            "verdict_first_half": combine([p.result for p in subsets["first_half"][c.claim]]),
            "second_half": " ".join(map(str, second)),
            "verdict_second_half": combine([p.result for p in subsets["second_half"][c.claim]]),
            "stable": stable, "replicates": replicate_text, "replicates_agree": agree,
        })
        for name, judged in subsets.items():
            part_rows += _part_rows(name, c.claim, judged[c.claim])
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS), pd.DataFrame(part_rows,
                                                                   columns=PART_COLUMNS)


def claims_markdown(table: pd.DataFrame, thresholds: Thresholds,
                    experts: pd.DataFrame | None = None) -> str:
    """The claims table, the replication check and the verdict rule in markdown; with
    ``experts`` (results/summary/experts.csv) also the expert replicates' spread, which the
    normalised scores and C4 are measured against."""
    def cell(text) -> str:
        return str(text).replace("|", "\\|")

    lines = ["| claim | statement | ours | 95 % CI | P(improvement) [95 % CI] | paper | verdict |",
             "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.claim} | {cell(r.statement)} | {cell(r.ours)} | {cell(r.ci)} | "
                     f"{cell(r.p_improvement)} | {cell(r.paper)} | **{r.verdict}** |")
    seeds = table.seeds.iloc[0] if len(table) else ""
    lines += ["", f"Replication check: seeds {seeds}; first half "
              f"{table.first_half.iloc[0] if len(table) else ''}, second half "
              f"{table.second_half.iloc[0] if len(table) else ''}.", "",
              "| claim | verdict | first half | second half | stable | per expert replicate "
              "(first part's estimate, verdict) | replicates agree | detectable difference "
              "(open parts: CI half-width) |", "|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.claim} | {r.verdict} | {r.verdict_first_half} | "
                     f"{r.verdict_second_half} | {'yes' if r.stable else '**no**'} | "
                     f"{cell(r.replicates)} | {'yes' if r.replicates_agree else '**no**'} | "
                     f"{cell(r.detectable)} |")
    b = thresholds.bootstrap
    lines += ["", f"Verdict rule: each part of a claim has a {100 * b.confidence:.0f} % "
              f"percentile bootstrap CI over seeds ({b.resamples} resamples, seed {b.seed}) of "
              f"the {thresholds.statistic} (Table 3 cells: the mean); a claim is supported when "
              "every part's CI lies on the claim's side, not supported when some part's CI lies "
              "wholly on the other side, inconclusive otherwise. Stable: neither half of the "
              "seeds has a CI or a point estimate on the other side from the whole's estimate. "
              f"Thresholds (config claims): success rate > {thresholds.success_rate}, mean "
              f"|g_F - 15| < {thresholds.follower_distance_error_m} m, Table 3 within "
              f"{100 * thresholds.table3_points:.0f} points, at most "
              f"{100 * thresholds.above_expert:.0f} % above the demonstrating expert, "
              f"'comparable' within {thresholds.comparable_margin} of the expert's return "
              "(auvpaper/eval/claims.py)."]
    if experts is not None:
        lines += ["", "Expert replicates (`results/summary/experts.csv`): each replicate's "
                  "optimal and sub-optimal pair as selected (joint rollouts, "
                  "`results/experts/e{k}/selection.csv`) and the optimal pair's evaluation "
                  "(`results/eval/expert/e{k}/metrics.csv`); then the mean, min, max and "
                  "standard deviation over the replicates. Every imitation run is normalised "
                  "by its own replicate's optimal return, IPPO by their mean.", "",
                  experts_markdown(experts).rstrip()]
    return "\n".join(lines) + "\n"
