"""The verdict machinery of the claims table (SPEC §11): parts, their combination into a
verdict, and the replication check; the claims themselves are in :mod:`auvpaper.eval.claims`.

A claim has *parts*, each one statistic with the region where the claim holds:
- a comparison of two methods (``compare``): the difference of their statistic over seeds (IQM
  by default, config ``claims.statistic``) must be > 0 (or < 0 where smaller is better); the
  probability of improvement is reported beside it;
- an equivalence (``comparable``): the difference lies within +- ``comparable_margin``;
- a threshold (``threshold``): a method's statistic above or below a config value (``claims``).
Every part has a CI over the study's units (:mod:`auvpaper.eval.stats`). A part *holds* when its
CI at the stated confidence (``claims.bootstrap.confidence``, 95 %) lies inside its region (an
equivalence: its 90 % CI, the two one-sided tests at 5 % each); it is *contradicted* when its CI
at the Bonferroni-adjusted level 1 - alpha / m (m: the claim's parts) lies wholly outside, so
that a claim of six parts is not called "not supported" on one part's 1-in-20 miss; else it is
*open*. A claim is ``supported`` when every part holds (an intersection-union test: no
adjustment needed), ``not supported`` when some part is contradicted, else ``inconclusive``;
then the table gives each open part's minimum detectable effect at 80 % power (``mde_80``,
about 2.8 standard errors): the smallest true difference this design finds four times in five.

A comparison of two methods that ran the same seeds is paired (their runs share the seed, the
expert replicate and the evaluation draws): the CI of the seeds' differences over the shared
units; otherwise each method's runs at their own units, the expert replicates for a method that
learns from an expert, the seeds for one that does not (IPPO). Success rates carry the episodes'
binomial noise (``episodes``).

Replication check (Henderson et al. 2018), by expert: every claim is judged again on the study
without each expert replicate in turn (its imitation runs left out; IPPO runs, which have no
expert, are kept whole), and on the runs of each replicate alone. Seeds of one expert are not
independent draws, so halves of the seeds would replicate the expert, not the study; with a
single replicate there is none to leave out, and the check falls back to the two halves of the
sorted seeds. A verdict is ``stable`` when no such subset contradicts the whole: no subset's CI
lies on the other side of a part's region from the whole's point estimate, and every subset's
point estimate lies on the whole's side. ``replicates_agree`` applies the same test to the
expert replicates alone; with one seed per expert (the default design) a replicate alone is
one run, with no interval to judge, and ``replicates_agree`` is empty.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import pandas as pd

from auvpaper.config import PAPER_TASKS, Roles, Thresholds  # config keys roles, claims
from auvpaper.eval.stats import (
    Estimate,
    Interval,
    are_paired,
    at_confidence,
    difference,
    estimate,
    minimum_detectable_effect,
)
from auvpaper.eval.stats import probability_of_improvement as p_improvement

SUPPORTED, NOT_SUPPORTED, INCONCLUSIVE = "supported", "not supported", "inconclusive"
NOT_APPLICABLE = "not applicable"  # a claim with no part in the study (C8 on tasks of its own)
RESULTS = {1: "holds", -1: "contradicted", 0: "open"}  # of one part
CLAIM_COLUMNS = ["claim", "statement", "statistic", "ours", "ci", "p_improvement", "mde_80",
                 "paper", "verdict", "seeds", "replication", "verdicts_replication", "stable",
                 "replicates", "replicates_agree"]
PART_COLUMNS = ["subset", "claim", "part", "unit", "method_a", "method_b", "n_a", "n_b",
                "mean_a", "iqm_a", "mean_b", "iqm_b", "point", "low", "high", "se", "df",
                "lower", "upper",
                "p_improvement", "p_low", "p_high", "result", "paired", "hold_low",
                "hold_high", "contra_low", "contra_high", "mde_80", "values_a", "values_b"]
EXPERT_METHOD = "expert"  # evaluation rows of the experts themselves



@dataclass(frozen=True)
class Part:
    """One statistic of a claim with its CI and the region (lower, upper) where the claim
    holds; for comparisons ``a`` and ``b`` are the two methods, for thresholds ``b`` is None.
    ``at(confidence)`` is the same statistic's interval at another level: the equivalence's
    90 % (``hold_confidence``) and the Bonferroni level of its claim (``contra_confidence``,
    set by :func:`adjusted`)."""

    name: str
    unit: str
    a: Estimate
    b: Estimate | None
    value: Interval
    lower: float
    upper: float
    method_a: str = ""
    method_b: str = ""
    p_improvement: Interval | None = None  # P(a better than b) with its CI, comparisons only
    values_a: tuple = ()
    values_b: tuple = ()
    at: Callable[[float], Interval] | None = None
    confidence: float = 0.95       # of ``value``
    hold_confidence: float = 0.95  # the level at which the part holds (equivalence: 90 %)
    contra_confidence: float = 0.95  # the level at which it is contradicted (Bonferroni)
    paired: bool = False

    def _interval(self, confidence: float) -> Interval:
        if self.at is None or confidence == self.confidence:
            return self.value
        return self.at(confidence)

    @cached_property
    def hold_interval(self) -> Interval:
        return self._interval(self.hold_confidence)

    @cached_property
    def contra_interval(self) -> Interval:
        return self._interval(self.contra_confidence)

    @cached_property
    def result(self) -> int:
        """+1 the holding CI lies inside the region, -1 the adjusted CI wholly outside, 0 open
        (or no CI)."""
        lo, hi = self.hold_interval.low, self.hold_interval.high
        if not (np.isfinite(lo) and np.isfinite(hi)):
            return 0
        if self.lower < lo and hi < self.upper:
            return 1
        c = self.contra_interval
        if c.high < self.lower or c.low > self.upper:
            return -1
        return 0

    @property
    def side(self) -> int:
        """+1 when the point estimate lies inside the region, else -1."""
        return 1 if self.lower < self.value.point < self.upper else -1

    @property
    def mde(self) -> float:
        """The minimum detectable effect at 80 % power of this part's statistic."""
        return minimum_detectable_effect(self.value, self.confidence)


def adjusted(parts: list[Part]) -> list[Part]:
    """A claim's parts with their contradiction level Bonferroni-adjusted over the claim's
    ``len(parts)`` parts: 1 - alpha / m."""
    m = max(len(parts), 1)
    return [replace(p, contra_confidence=1 - (1 - p.confidence) / m) for p in parts]


def combine(results: list[int]) -> str:
    if not results:
        return NOT_APPLICABLE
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
        self.tasks = [self.task(t) for t in PAPER_TASKS
                      if self.task(t) in set(self.evaluation.task)]
        self.delay_values = sorted(float(d) for d in self.delays.delay_s.unique())
        experts = self.training[["method", "seed", "expert"]].drop_duplicates(["method", "seed"])
        self.evaluation = _with_expert(self.evaluation, experts, "evaluation summary")
        d = self.delays.assign(method=self.delay_method)
        self.delays = _with_expert(d, experts, "delay episodes")

    def task(self, paper_task: str) -> str:
        """The study's task in the role of the paper's ``paper_task`` (config claims.tasks)."""
        return self.thresholds.tasks.of(paper_task)

    def seeds(self) -> list[int]:
        return sorted(int(s) for s in self.training.seed.unique())

    def replicate_of(self, method: str, seeds) -> np.ndarray:
        """The expert replicate each run (``method``, seed) learned from, NaN for a method
        that learns from no expert: the units its intervals are over."""
        t = self.training[self.training.method == method].drop_duplicates("seed")
        experts = pd.to_numeric(t.expert, errors="coerce").astype(float).to_numpy(na_value=np.nan)
        by_seed = dict(zip(t.seed.astype(float), experts, strict=True))
        return np.array([by_seed.get(float(x), np.nan) for x in seeds], dtype=float)

    def seeds_per_replicate(self) -> int:
        """The most seeds of one method that learned from one expert replicate (0: none)."""
        t = self.training.dropna(subset=["expert"]).drop_duplicates(["method", "seed"])
        return int(t.groupby(["method", "expert"]).size().max()) if len(t) else 0

    def replicates(self) -> list[int]:
        return sorted(int(k) for k in self.training.expert.dropna().unique())

    def subset(self, seeds: list[int] | None = None, replicate: int | None = None,
               without: int | None = None) -> Study:
        """The study on some ``seeds`` (every method), on the runs of expert ``replicate``
        only, or ``without`` one replicate's runs (IPPO runs kept whole in both)."""
        def keep(t: pd.DataFrame) -> pd.DataFrame:
            m = pd.Series(True, index=t.index)
            if seeds is not None:
                m &= t.seed.isin(seeds) | (t.method == EXPERT_METHOD)
            if replicate is not None:
                m &= t.expert.isna() | (t.expert == replicate)
            if without is not None:
                m &= t.expert.isna() | (t.expert != without)
            return t[m]

        out = copy.copy(self)  # the tables already carry the expert column
        out.training, out.evaluation, out.delays = (keep(t) for t in
                                                    (self.training, self.evaluation, self.delays))
        if replicate is not None:
            out.selections = {replicate: self.selections[replicate]}
        if without is not None:
            out.selections = {k: v for k, v in self.selections.items() if k != without}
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


# ---------------------------------------------------------------- parts


def _units(s: Study, method: str, values: pd.DataFrame) -> np.ndarray:
    """The unit of each of ``method``'s values: a ``unit`` column where the values bring one
    (a normalised score: its normaliser), else the replicate each run learned from."""
    if "unit" in values:
        return values["unit"].to_numpy(dtype=float, na_value=np.nan)
    return s.replicate_of(method, values.seed)


def _episodes(values: pd.DataFrame):
    """The episodes behind each success rate (a ``episodes`` column), else None."""
    return values["episodes"].to_numpy(float) if "episodes" in values else None


def compare(s: Study, name: str, unit: str, a: str, b: str,
            values: Callable[[str], pd.DataFrame], larger_is_better: bool = True,
            hold_confidence: float | None = None) -> Part:
    """Method ``a`` better than ``b``: their difference (a - b) > 0, or < 0 if smaller wins;
    paired by seed when both ran the same seeds, else each side at its own units."""
    th = s.thresholds
    va, vb = values(a), values(b)
    ga, gb = _units(s, a, va), _units(s, b, vb)
    ea, eb = _episodes(va), _episodes(vb)
    per_run = None if ea is None or eb is None else float(np.mean(np.r_[ea, eb]))
    sign = 1.0 if larger_is_better else -1.0
    p = p_improvement(sign * va.value, sign * vb.value, th.bootstrap, ga, gb, va.seed, vb.seed)
    lower, upper = (0.0, np.inf) if larger_is_better else (-np.inf, 0.0)

    def at(confidence: float) -> Interval:
        return difference(va.value, vb.value, at_confidence(th.bootstrap, confidence),
                          th.statistic, ga, gb, va.seed, vb.seed, per_run)

    paired = are_paired(va.seed, vb.seed)
    conf = th.bootstrap.confidence
    return Part(name, unit, estimate(va.value, th.bootstrap, th.statistic, ga, ea),
                estimate(vb.value, th.bootstrap, th.statistic, gb, eb), at(conf), lower,
                upper, a, b, p, tuple(va.value), tuple(vb.value), at, conf,
                hold_confidence or conf, conf, paired)


def comparable(s: Study, name: str, unit: str, a: str, b: str,
               values: Callable[[str], pd.DataFrame], margin: float) -> Part:
    """``a`` and ``b`` comparable: their difference within +- ``margin``, judged by two
    one-sided tests at alpha each (the 1 - 2 alpha CI inside the margin)."""
    conf = s.thresholds.bootstrap.confidence
    part = compare(s, name, unit, a, b, values, hold_confidence=1 - 2 * (1 - conf))
    return replace(part, lower=-margin, upper=margin)


def threshold(s: Study, name: str, unit: str, method: str, values: pd.DataFrame,
              lower: float = -np.inf, upper: float = np.inf, statistic: str | None = None) -> Part:
    """A method's statistic over its runs inside (lower, upper); success rates (an
    ``episodes`` column) with their binomial noise."""
    th = s.thresholds
    groups, episodes = _units(s, method, values), _episodes(values)

    def at(confidence: float) -> Interval:
        e = estimate(values.value, at_confidence(th.bootstrap, confidence),
                     statistic or th.statistic, groups, episodes)
        return Interval(e.point, e.low, e.high, e.se, e.df)

    est = estimate(values.value, th.bootstrap, statistic or th.statistic, groups, episodes)
    conf = th.bootstrap.confidence
    return Part(name, unit, est, None, Interval(est.point, est.low, est.high, est.se, est.df),
                lower, upper, method, "", None, tuple(values.value), (), at, conf, conf, conf)


@dataclass(frozen=True)
class Claim:
    """A claim of the paper: its id, statement, what we measure, the paper's value, and its
    parts on a study."""

    claim: str
    statement: str
    statistic: str
    paper: str
    parts: Callable[[Study], list[Part]]
    note: Callable[[Study], str] | None = None  # extra text for "ours" (not judged)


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
    text = (f"{p.name}: {what} {_signed(p.value.point)} [{_signed(p.value.low)}, "
            f"{_signed(p.value.high)}] (claim: {region}) {RESULTS[p.result]}")
    if p.hold_confidence != p.confidence:
        h = p.hold_interval
        text += f" ({p.hold_confidence:.0%} CI [{_signed(h.low)}, {_signed(h.high)}])"
    if p.result < 0 and p.contra_confidence != p.confidence:
        c = p.contra_interval
        text += f" (at {100 * p.contra_confidence:.3g} %: [{_signed(c.low)}, {_signed(c.high)}])"
    return text


def judge(claims: list[Claim], study: Study) -> dict[str, list[Part]]:
    """claim -> its parts on ``study``, their contradiction level adjusted per claim."""
    return {c.claim: adjusted(c.parts(study)) for c in claims}


def halves(seeds: list[int]) -> tuple[list[int], list[int]]:
    """The sorted seeds split in two (the first half takes the odd one out)."""
    s = sorted(seeds)
    k = (len(s) + 1) // 2
    return s[:k], s[k:]


def _part_rows(subset: str, claim: str, parts: list[Part]) -> list[dict]:
    rows = []
    for p in parts:
        p_imp = p.p_improvement or Interval(np.nan, np.nan, np.nan)
        b = p.b or Estimate(point=np.nan, low=np.nan, high=np.nan)
        rows.append({"subset": subset, "claim": claim, "part": p.name, "unit": p.unit,
                     "method_a": p.method_a, "method_b": p.method_b, "n_a": p.a.n, "n_b": b.n,
                     "mean_a": p.a.mean, "iqm_a": p.a.iqm, "mean_b": b.mean, "iqm_b": b.iqm,
                     "point": p.value.point, "low": p.value.low, "high": p.value.high,
                     "se": p.value.se, "df": p.value.df,
                     "lower": p.lower, "upper": p.upper, "p_improvement": p_imp.point,
                     "p_low": p_imp.low, "p_high": p_imp.high, "result": p.result,
                     "paired": p.paired, "hold_low": p.hold_interval.low,
                     "hold_high": p.hold_interval.high, "contra_low": p.contra_interval.low,
                     "contra_high": p.contra_interval.high, "mde_80": p.mde,
                     "values_a": " ".join(f"{v:.6g}" for v in p.values_a),
                     "values_b": " ".join(f"{v:.6g}" for v in p.values_b)})
    return rows


def replication_subsets(study: Study) -> dict[str, tuple[str, Study]]:
    """The subsets the replication check judges each claim on, by name, with what they hold:
    the study without each expert replicate, or with fewer than two replicates the two halves
    of the sorted seeds."""
    replicates = study.replicates()
    if len(replicates) >= 2:
        return {f"without_e{k}": (f"without e{k}", study.subset(without=k)) for k in replicates}
    first, second = halves(study.seeds())
    return {"first_half": (f"seeds {' '.join(map(str, first))}", study.subset(seeds=first)),
            "second_half": (f"seeds {' '.join(map(str, second))}", study.subset(seeds=second))}


def claims_tables(claims: list[Claim], study: Study) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The claims table (one row per claim) and the parts table (one row per claim part and
    subset: all runs, each replication subset, each expert replicate) of ``claims`` judged on
    ``study``."""
    seeds = study.seeds()
    whole = judge(claims, study)
    replication = {name: (what, judge(claims, sub))
                   for name, (what, sub) in replication_subsets(study).items()}
    subsets = {"all": whole, **{name: judged for name, (_, judged) in replication.items()}}
    alone = study.seeds_per_replicate() > 1  # one seed per expert: a replicate alone is a run
    for k in study.replicates() if alone else []:
        subsets[f"e{k}"] = judge(claims, study.subset(replicate=k))
    rows, part_rows = [], []
    for c in claims:
        parts = whole[c.claim]
        verdict = combine([p.result for p in parts])
        stable = not any(contradicts(parts, judged[c.claim])
                         for _, judged in replication.values())
        reps = [k for k in subsets if k.startswith("e")]
        agree = (not any(contradicts(parts, subsets[k][c.claim]) for k in reps)) if alone \
            else None  # nothing to judge a replicate alone on
        replicate_text = "; ".join(
            f"{k}: {_signed(subsets[k][c.claim][0].value.point)} "
            f"({combine([p.result for p in subsets[k][c.claim]])})" for k in reps
            if subsets[k][c.claim])
        open_parts = [p for p in parts if p.result == 0]
        ours = "; ".join(_ours(p, study.thresholds.statistic) for p in parts)
        if c.note is not None:
            ours += "; " + c.note(study)
        rows.append({
            "claim": c.claim, "statement": c.statement, "statistic": c.statistic, "ours": ours,
            "ci": "; ".join(_ci(p) for p in parts),
            "p_improvement": "; ".join(
                f"{p.name}: {_g(p.p_improvement.point)} [{_g(p.p_improvement.low)}, "
                f"{_g(p.p_improvement.high)}]" for p in parts if p.p_improvement is not None),
            "mde_80": "; ".join(f"{p.name}: {_g(p.mde)}" for p in open_parts),
            "paper": c.paper, "verdict": verdict, "seeds": " ".join(map(str, seeds)),
            "replication": "; ".join(what for what, _ in replication.values()),
            "verdicts_replication": "; ".join(
                f"{what}: {combine([p.result for p in judged[c.claim]])}"
                for what, judged in replication.values()),
            "stable": stable, "replicates": replicate_text, "replicates_agree": agree,
        })
        for name, judged in subsets.items():
            part_rows += _part_rows(name, c.claim, judged[c.claim])
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS), pd.DataFrame(part_rows,
                                                                   columns=PART_COLUMNS)
