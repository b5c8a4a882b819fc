"""Interval estimates over runs: mean and interquartile mean (IQM, Agarwal et al. 2021), their
confidence intervals, the CI of a difference between two methods (paired where the runs are),
and the probability of improvement.

The intervals are t-intervals on the study's independent units, chosen because they cover what
they state at ten runs where a percentile bootstrap does not (docs/evaluation.md, "Intervals";
``auvpaper coverage`` measures it at any design):
- the *unit* is what was drawn independently: the expert replicate for a method whose runs learn
  from one (MAGAIL, BC: seed s from replicate s mod K), the seed for one that learns from none
  (IPPO). A caller names each value's replicate (``groups``);
- the standard error is the cluster-robust (linearised) one of the pooled statistic: each run's
  influence on it (the mean: its deviation / N; the IQM: its winsorized deviation / h, h the
  runs kept, Tukey and McLaughlin 1963), summed within each unit, the units' sums' spread.
  With one run per unit this is the t-interval of the mean and the Tukey-McLaughlin interval of
  the trimmed mean (Wilcox, "Introduction to robust estimation", §4.4);
- the quantile is Student's t with (units - 1) degrees of freedom (the IQM: at most h - 1);
  a difference of independent methods takes Welch-Satterthwaite's;
- success rates (``episodes`` given: each value a rate of that many Bernoulli episodes) get a
  Wilson interval at the design's effective sample size, degrees-of-freedom-adjusted as in
  Korn and Graubard (1998): the episodes' binomial noise stays in the interval where every run
  succeeded (100/100 is not certainty), and it is not symmetric next to 100 %;
- a difference of two methods whose runs share seeds (and so experts, and evaluation draws) is
  *paired*: the difference of each shared unit's influences, one unit resampled for both sides.

The probability of improvement keeps a seeded bootstrap (percentile; paired as the difference).
A statistic of fewer than two values or units has no interval (NaN bounds).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import pandas as pd

from auvpaper.config import Bootstrap  # config key claims.bootstrap

STATISTICS = ("iqm", "mean")
MDE_POWER = 0.8  # the power of the minimum detectable effect the claims table reports


def _scipy_stats():
    """scipy.stats, loaded on first use: its import costs ~0.7 s of CPU, which the episode jobs
    (they import this module through the evaluations' modules, never call it) do not pay."""
    import scipy.stats

    return scipy.stats


@dataclass(frozen=True)
class Interval:
    """A point estimate with its confidence interval (a difference, a probability), its standard
    error and the degrees of freedom of the interval's quantile (NaN where none)."""

    point: float
    low: float
    high: float
    se: float = float("nan")
    df: float = float("nan")

    @property
    def half_width(self) -> float:
        return (self.high - self.low) / 2


@dataclass(frozen=True)
class Estimate(Interval):
    """One method's values over seeds: mean, IQM, and the CI of ``statistic`` (its ``point``)."""

    n: int = 0
    mean: float = float("nan")
    iqm: float = float("nan")


NAN_INTERVAL = Interval(np.nan, np.nan, np.nan)


def iqm(values, axis: int = -1):
    """Interquartile mean: the mean of the middle 50 % (``int(n / 4)`` trimmed from each end,
    as ``scipy.stats.trim_mean(values, 0.25)``, without its ~1 ms of argument handling)."""
    a = np.sort(np.asarray(values, dtype=float), axis=axis)
    n = a.shape[axis]
    cut = int(0.25 * n)
    return np.take(a, np.arange(cut, n - cut), axis=axis).mean(axis=axis)


def _mean(values, axis: int = -1):
    return np.mean(values, axis=axis)


def statistic_function(name: str):
    """The aggregate called ``name`` (``iqm`` or ``mean``), vectorised over an axis."""
    if name not in STATISTICS:
        raise ValueError(f"unknown statistic {name!r} (claims.statistic; one of {STATISTICS})")
    return iqm if name == "iqm" else _mean


def sample(values, groups=None) -> tuple[np.ndarray, np.ndarray | None]:
    """The finite ``values`` and the replicate (``groups``) of each, or None for independent
    values: no groups given, every group missing (NaN, a method without an expert), or one
    replicate only (no expert level: its seeds are the units)."""
    v = np.asarray(values, dtype=float).ravel()
    keep = np.isfinite(v)
    g = _groups(groups, v.size)
    if g is None:
        return v[keep], None
    g = g[keep]
    return v[keep], (g if np.unique(g).size > 1 else None)


def _groups(groups, n: int) -> np.ndarray | None:
    """``groups`` as floats (one per value), None when absent or all missing."""
    if groups is None:
        return None
    g = np.asarray(pd.to_numeric(pd.Series(np.asarray(groups, dtype=object).ravel()),
                                 errors="coerce"), dtype=float)
    if g.size != n:
        raise ValueError(f"{n} values but {g.size} replicates to group them by")
    missing = np.isnan(g)
    if missing.all():
        return None
    if missing.any():
        raise ValueError("some values name an expert replicate and some do not: a method's "
                         "runs are either all nested in experts or none")
    return g


def kept(n: int) -> int:
    """How many of ``n`` values the IQM averages (``scipy.stats.trim_mean``'s cut of
    ``int(n / 4)`` from each end)."""
    return n - 2 * int(0.25 * n)


def influence(values: np.ndarray, statistic: str) -> np.ndarray:
    """Each value's linearised influence on ``statistic`` of all values (they sum to 0): the
    mean's (v - mean) / n; the IQM's (w - mean(w)) / h with w the values winsorized at the
    IQM's cut points and h the values it keeps."""
    statistic_function(statistic)
    v = np.asarray(values, dtype=float)
    n = v.shape[0]
    if statistic == "mean":
        return (v - v.mean(axis=0)) / n
    cut = int(0.25 * n)
    s = np.sort(v, axis=0)
    w = np.clip(v, s[cut], s[n - cut - 1])
    return (w - w.mean(axis=0)) / (n * (1 - 2 * 0.25))


def _units(n: int, groups: np.ndarray | None) -> np.ndarray:
    """The independent unit of each value: its replicate, or itself."""
    if groups is None:
        return np.arange(n)
    return np.unique(groups, return_inverse=True)[1]


def cluster_variance(phi: np.ndarray, units: np.ndarray) -> tuple[np.ndarray, int]:
    """The cluster-robust variance of a statistic with influences ``phi`` (values first, any
    trailing axes), the units' sums' spread K / (K - 1) * sum_j S_j^2, and K."""
    k = int(units.max()) + 1 if units.size else 0
    sums = np.zeros((k, *phi.shape[1:]))
    np.add.at(sums, units, phi)
    return k / max(k - 1, 1) * (sums ** 2).sum(axis=0), k


def _df(statistic: str, units: int, n: int) -> float:
    return float(units - 1 if statistic == "mean" else min(units - 1, kept(n) - 1))


@lru_cache(maxsize=4096)
def _t(confidence: float, df: float) -> float:
    """Student's t quantile of a two-sided ``confidence`` interval (cached: scipy's ppf costs
    ~0.1 ms and a claims table asks for the same few thousands of times)."""
    return float(_scipy_stats().t.ppf(0.5 + confidence / 2, df))


def _t_interval(point: float, variance: float, df: float, confidence: float) -> tuple:
    se = float(np.sqrt(max(variance, 0.0)))
    half = _t(confidence, df) * se
    return point - half, point + half, se


def _episodes(episodes, values: np.ndarray) -> np.ndarray | None:
    """The episodes behind each success rate in ``values`` (None: the values are no rates),
    checked with the finite rates."""
    if episodes is None:
        return None
    m = np.broadcast_to(np.asarray(episodes, dtype=float), values.shape).astype(float)
    if not (np.isfinite(m).all() and (m >= 1).all()):
        raise ValueError(f"episodes per success rate must be positive counts, got {m.tolist()}")
    rates = values[np.isfinite(values)]
    if ((rates < 0) | (rates > 1)).any():
        raise ValueError(f"success rates must lie in [0, 1], got {rates.tolist()}")
    return m


def wilson(p: float, n: float, z: float) -> tuple[float, float]:
    """The Wilson score interval of a proportion ``p`` seen in ``n`` trials, quantile ``z``."""
    d = 1 + z * z / n
    center = (p + z * z / (2 * n)) / d
    half = z / d * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low = 0.0 if p <= 0 else max(0.0, center - half)
    return low, (1.0 if p >= 1 else min(1.0, center + half))


def _success_interval(point: float, variance: float, trials: float, df: float,
                      confidence: float) -> tuple:
    """Korn and Graubard's construction with Wilson's interval in place of Clopper-Pearson's:
    Wilson at the effective sample size p(1 - p) / variance, shrunk by (z / t_df)^2 for the few
    units the variance comes from, at most the episodes behind the statistic (all of them where
    the runs show no spread or p is 0 or 1)."""
    z = float(_scipy_stats().norm.ppf(0.5 + confidence / 2))
    n_eff = trials
    if variance > 0 and 0 < point < 1:
        n_eff = min(trials, point * (1 - point) / variance * (z / _t(confidence, df)) ** 2)
    low, high = wilson(point, n_eff, z)
    # the standard error the interval stands for (its half-width over the t quantile), so a
    # minimum detectable effect of a success rate keeps the episodes' noise too
    return low, high, (high - low) / (2 * _t(confidence, df))


def _binomial_floor(point: float, trials: float) -> float:
    """The smallest variance a success statistic over ``trials`` episodes can have: binomial at
    the Agresti-Caffo rate (one success and one failure added), so 100/100 is not certain."""
    p = (point * trials + 1) / (trials + 2)
    return p * (1 - p) / trials


def estimate(values, settings: Bootstrap, statistic: str = "iqm", groups=None,
             episodes=None) -> Estimate:
    """Mean, IQM and the CI of ``statistic`` over the runs' ``values``; ``groups``: the expert
    replicate of each run (the units), None for independent runs; ``episodes``: the values are
    success rates over that many episodes each (a number or one per value)."""
    raw = np.asarray(values, dtype=float).ravel()
    m = _episodes(episodes, raw)
    v, g = sample(raw, groups)
    if m is not None:
        m = m[np.isfinite(raw)]
    f = statistic_function(statistic)
    if v.size == 0:
        return Estimate(point=np.nan, low=np.nan, high=np.nan)
    point = float(f(v))
    low = high = se = df = np.nan
    units = _units(v.size, g)
    k = int(units.max()) + 1
    if v.size >= 2 and k >= 2:
        var, _ = cluster_variance(influence(v, statistic), units)
        df = _df(statistic, k, v.size)
        if m is None:
            low, high, se = _t_interval(point, float(var), df, settings.confidence)
        else:
            trials = _trials(m.mean(), v.size, statistic)
            low, high, se = _success_interval(point, float(var), trials, df,
                                              settings.confidence)
    return Estimate(point=point, low=float(low), high=float(high), se=float(se), df=float(df),
                    n=int(v.size), mean=float(v.mean()), iqm=float(iqm(v)))


def are_paired(seeds_a, seeds_b) -> bool:
    """Whether two methods' runs pair up by seed: both ran the same seeds, each once."""
    sa = np.asarray(seeds_a, dtype=float).ravel()
    sb = np.asarray(seeds_b, dtype=float).ravel()
    return bool(np.unique(sa).size == sa.size == sb.size and set(sa) == set(sb))


def _pairs(a, b, pairs_a, pairs_b, ga, gb) -> tuple | None:
    """The runs of ``a`` and ``b`` matched by their seeds (``pairs_*``) with the unit of each
    pair, or None when the two sides do not run the same seeds (then they are independent).
    A pair's unit is its expert replicate on either side (replicates linked through a shared
    seed are one unit), else its seed."""
    if pairs_a is None or pairs_b is None:
        return None
    sa = np.asarray(pairs_a, dtype=float).ravel()
    sb = np.asarray(pairs_b, dtype=float).ravel()
    if sa.size != len(a) or sb.size != len(b):
        raise ValueError(f"{len(a)} and {len(b)} values but {sa.size} and {sb.size} seeds to "
                         "pair them by")
    if not are_paired(sa, sb):
        return None
    ia, ib = np.argsort(sa), np.argsort(sb)
    xa, xb = np.asarray(a, float)[ia], np.asarray(b, float)[ib]
    labels = np.arange(sa.size)
    for g, order in ((_groups(ga, sa.size), ia), (_groups(gb, sb.size), ib)):
        if g is not None and np.unique(g).size > 1:  # one replicate: its seeds are the units
            labels = _merge_units(labels, g[order])
    keep = np.isfinite(xa) & np.isfinite(xb)
    units = np.unique(labels[keep], return_inverse=True)[1] if keep.any() else labels[keep]
    return xa[keep], xb[keep], units


def _merge_units(labels: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """Unit labels where pairs sharing a label or a group are one unit (connected parts)."""
    parent = list(range(labels.size))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for key in (labels, groups):
        first: dict[float, int] = {}
        for i, value in enumerate(key.tolist()):
            j = first.setdefault(value, i)
            parent[root(i)] = root(j)
    return np.array([root(i) for i in range(labels.size)])


def _side(v: np.ndarray, g, statistic: str, episodes) -> tuple[float, float]:
    """One independent side of a difference: the statistic's variance (at least the binomial
    floor for success rates over ``episodes`` per run) and its degrees of freedom."""
    units = _units(v.size, g)
    var, k = cluster_variance(influence(v, statistic), units)
    var = float(var)
    if episodes is not None:
        var = max(var, _binomial_floor(float(statistic_function(statistic)(v)),
                                       _trials(episodes, v.size, statistic)))
    return var, _df(statistic, k, v.size)


def _trials(episodes: float, n: int, statistic: str) -> float:
    """The episodes behind a statistic of ``n`` runs of ``episodes`` each (the IQM: its kept)."""
    return float(episodes) * (kept(n) if statistic == "iqm" else n)


def difference(a, b, settings: Bootstrap, statistic: str = "iqm", groups_a=None,
               groups_b=None, pairs_a=None, pairs_b=None, episodes=None) -> Interval:
    """``statistic(a) - statistic(b)`` with a CI. Paired when ``pairs_a`` and ``pairs_b`` (each
    run's seed) name the same seeds on both sides: the difference's influences summed per shared
    unit. Otherwise each side at its own units (``groups_*``: as in :func:`estimate`),
    Welch-Satterthwaite degrees of freedom. ``episodes``: both sides are success rates over that
    many episodes per run (the binomial floor of each side's variance)."""
    f = statistic_function(statistic)
    paired = _pairs(a, b, pairs_a, pairs_b, groups_a, groups_b)
    if paired is not None:
        xa, xb, units = paired
        if xa.size == 0:
            return NAN_INTERVAL
        point = float(f(xa) - f(xb))
        k = int(units.max()) + 1
        if k < 2:
            return Interval(point, np.nan, np.nan)
        phi = influence(xa, statistic) - influence(xb, statistic)
        var, _ = cluster_variance(phi, units)
        var = float(var)
        if episodes is not None:
            trials = _trials(episodes, xa.size, statistic)
            var = max(var, _binomial_floor(float(f(xa)), trials)
                      + _binomial_floor(float(f(xb)), trials))
        df = _df(statistic, k, xa.size)
        low, high, se = _t_interval(point, var, df, settings.confidence)
        return Interval(point, float(low), float(high), se, df)
    (a, ga), (b, gb) = sample(a, groups_a), sample(b, groups_b)
    if a.size == 0 or b.size == 0:
        return NAN_INTERVAL
    point = float(f(a) - f(b))
    if a.size < 2 or b.size < 2:
        return Interval(point, np.nan, np.nan)
    sides = [_side(x, g, statistic, episodes) for x, g in ((a, ga), (b, gb))]
    var = sum(v for v, _ in sides)
    df = (var ** 2 / sum(v ** 2 / d for v, d in sides) if var > 0
          else min(d for _, d in sides))
    low, high, se = _t_interval(point, var, df, settings.confidence)
    return Interval(point, float(low), float(high), se, float(df))


def resample_counts(n: int, groups: np.ndarray | None, resamples: int,
                    rng: np.random.Generator) -> np.ndarray:
    """How often each of ``n`` values is drawn in each bootstrap resample, (resamples, n):
    ``n`` draws with replacement for independent values; for values nested in ``groups``, the
    groups drawn with replacement, then each drawn group's own number of values from it."""
    if groups is None:
        return rng.multinomial(n, np.full(n, 1.0 / n), size=resamples)
    labels, inverse = np.unique(groups, return_inverse=True)
    picks = rng.integers(len(labels), size=(resamples, len(labels)))
    counts = np.zeros((resamples, n), dtype=np.int64)
    for j in range(len(labels)):
        members = np.flatnonzero(inverse == j)
        times = (picks == j).sum(axis=1)  # how often group j was drawn, per resample
        counts[:, members] = rng.multinomial(times * members.size,
                                             np.full(members.size, 1.0 / members.size))
    return counts


def _wins(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[:, None] > b[None, :]) + 0.5 * (a[:, None] == b[None, :])


def probability_of_improvement(a, b, settings: Bootstrap, groups_a=None, groups_b=None,
                               pairs_a=None, pairs_b=None) -> Interval:
    """Probability that a random seed of ``a`` scores above one of ``b`` (larger is better;
    ties count half; rliable's ``probability_of_improvement``), with the interval of a
    proportion (``_proportion_interval``: Wilson at the effective number of comparisons, the
    seeded bootstrap's variance for its spread, so an estimate of 0 or 1 from ten units is not
    certain; a percentile bootstrap covered 0.58-0.93 at ten units). Paired runs (``pairs_*`` as
    in :func:`difference`) draw their shared units once for both sides, and a run is compared
    with the other side's runs of the other units only (a random run of each, independently
    drawn); independent sides are resampled each at their own units."""
    rng = np.random.default_rng(settings.seed)
    paired = _pairs(a, b, pairs_a, pairs_b, groups_a, groups_b)
    if paired is not None:
        xa, xb, units = paired
        if xa.size == 0 or int(units.max()) + 1 < 2:
            return NAN_INTERVAL
        other = units[:, None] != units[None, :]
        w = _wins(xa, xb) * other
        point = float(w.sum() / other.sum())
        c = resample_counts(xa.size, units if units.max() + 1 < xa.size else None,
                            settings.resamples, rng)
        p = (np.einsum("ri,ij,rj->r", c, w, c)
             / np.maximum(np.einsum("ri,ij,rj->r", c, other.astype(float), c), 1))
        k = int(units.max()) + 1
        return _proportion_interval(point, p, k * (k - 1) // 2, k - 1, settings)
    (a, ga), (b, gb) = sample(a, groups_a), sample(b, groups_b)
    if a.size == 0 or b.size == 0:
        return NAN_INTERVAL
    w = _wins(a, b)
    point = float(w.mean())
    if a.size < 2 or b.size < 2:
        return Interval(point, np.nan, np.nan)
    ca = resample_counts(a.size, ga, settings.resamples, rng)
    cb = resample_counts(b.size, gb, settings.resamples, rng)
    p = np.einsum("ri,ij,rj->r", ca, w, cb) / (ca.sum(axis=1) * cb.sum(axis=1))
    ka, kb = (int(_units(x.size, g).max()) + 1 for x, g in ((a, ga), (b, gb)))
    return _proportion_interval(point, p, _comparisons(point, ka, kb), min(ka, kb) - 1,
                                settings)


def _comparisons(point: float, m: int, n: int) -> float:
    """The independent comparisons a probability of improvement between independent sides of m
    and n units is worth: A(1 - A) over the variance of the Mann-Whitney statistic at A (Hanley
    and McNeil's, in Newcombe's 2006 form with N = (m + n) / 2), about 14-18 at ten units a side
    where the m n pairs would claim 100 (at a true 0.93 that claim covered 0.84). Paired sides
    keep the distinct pairs of units: their bootstrap variance is the pairing's, smaller."""
    big = (m + n) / 2 - 1
    return m * n / (1 + big * ((1 - point) / (2 - point) + point / (1 + point)))


def _proportion_interval(point: float, resampled: np.ndarray, comparisons: int, df: int,
                         settings: Bootstrap) -> Interval:
    """P(improvement)'s interval: the success rates' construction (``_success_interval``) with
    the bootstrap's variance of the statistic, at most ``comparisons`` independent comparisons
    (``_comparisons``), t with ``df`` degrees of freedom. ``auvpaper coverage --kind
    improvement`` measures it."""
    # the bootstrap's variance of a statistic over k units is (k - 1) / k of the unbiased one
    units = max(df, 1) + 1
    variance = float(np.var(resampled, ddof=1)) * units / (units - 1)
    low, high, _ = _success_interval(point, variance, comparisons, max(df, 1),
                                     settings.confidence)
    return Interval(point, low, high)


def band(matrix, settings: Bootstrap, groups=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``matrix`` (seeds, points): the mean over seeds and its t-interval on the
    units (NaN bounds with fewer than two; ``groups``: each seed's expert replicate, as in
    :func:`estimate`)."""
    m = np.asarray(matrix, dtype=float)
    mean = m.mean(axis=0)
    _, g = sample(np.zeros(m.shape[0]), groups)
    units = _units(m.shape[0], g)
    k = int(units.max()) + 1 if units.size else 0
    if k < 2:
        nan = np.full_like(mean, np.nan)
        return mean, nan, nan
    var, _ = cluster_variance(influence(m, "mean"), units)
    half = _t(settings.confidence, k - 1) * np.sqrt(var)
    return mean, mean - half, mean + half


def minimum_detectable_effect(interval: Interval, confidence: float,
                              power: float = MDE_POWER) -> float:
    """The smallest true effect a two-sided test at ``confidence`` detects with ``power``:
    (t_{1 - alpha/2} + t_{power}) SE, about 2.8 SE at 95 % and 80 %."""
    if not (np.isfinite(interval.se) and np.isfinite(interval.df)):
        return float("nan")
    q = _t(confidence, interval.df) + float(_scipy_stats().t.ppf(power, interval.df))
    return q * interval.se


def at_confidence(settings: Bootstrap, confidence: float) -> Bootstrap:
    """``settings`` at another confidence level (an equivalence's 90 %, an adjusted level)."""
    return replace(settings, confidence=confidence)
