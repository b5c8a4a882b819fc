"""Interval estimates over runs (Agarwal et al. 2021, "Deep RL at the edge of the statistical
precipice"): mean and interquartile mean (IQM), percentile bootstrap 95 % confidence intervals,
the CI of a difference between two methods, and the probability of improvement with its CI.

What is resampled follows how the runs were made (docs/evaluation.md, "What is resampled"):
- a method whose runs learn from no expert (IPPO) has independent seeds: a plain bootstrap over
  them (one task at a time, so rliable's stratified bootstrap over runs x tasks is a plain
  bootstrap over seeds), ``scipy.stats.bootstrap`` with the percentile method;
- a method whose runs learn from an expert replicate (MAGAIL, BC: seed s from replicate
  s mod K) has seeds nested in experts, and seeds of one expert are not independent: a
  two-level bootstrap (Saravanan et al. 2020, "Application of the hierarchical bootstrap to
  multi-level data in neuroscience"): draw K replicates with replacement, then, for each drawn
  replicate, as many of its seeds as it has, with replacement; the statistic of the pooled draw.
  A caller says so by passing each value's replicate (``groups``);
- two methods are resampled independently, each at its own levels (rliable's
  ``StratifiedIndependentBootstrap``).

Resampling is seeded (``numpy.random.Generator``), so the same values give the same intervals.
rliable itself is not used: version 1.2.0 needs ``arch < 8``, which fails on import with pandas
3, and its resampling draws from numpy's global random state whatever ``random_state`` it is
given. A statistic of fewer than two values has no interval (NaN bounds): one seed cannot show
spread.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from auvpaper.config import Bootstrap  # config key claims.bootstrap

STATISTICS = ("iqm", "mean")


def _scipy_stats():
    """scipy.stats, loaded on first use: its import costs ~0.7 s of CPU, which the episode jobs
    (they import this module through the evaluations' modules, never call it) do not pay."""
    import scipy.stats

    return scipy.stats


@dataclass(frozen=True)
class Interval:
    """A point estimate with its confidence interval (a difference, a probability)."""

    point: float
    low: float
    high: float

    @property
    def half_width(self) -> float:
        return (self.high - self.low) / 2


@dataclass(frozen=True)
class Estimate(Interval):
    """One method's values over seeds: mean, IQM, and the CI of ``statistic`` (its ``point``)."""

    n: int = 0
    mean: float = float("nan")
    iqm: float = float("nan")


def iqm(values, axis: int = -1):
    """Interquartile mean: the mean of the middle 50 % (25 % trimmed from each end)."""
    return _scipy_stats().trim_mean(values, proportiontocut=0.25, axis=axis)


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
    replicate only (no expert level to resample: the plain bootstrap over its seeds)."""
    v = np.asarray(values, dtype=float).ravel()
    keep = np.isfinite(v)
    if groups is None:
        return v[keep], None
    g = np.asarray(pd.to_numeric(pd.Series(np.asarray(groups, dtype=object).ravel()),
                                 errors="coerce"), dtype=float)
    if g.shape != v.shape:
        raise ValueError(f"{v.size} values but {g.size} replicates to group them by")
    g = g[keep]
    missing = np.isnan(g)
    if missing.all():
        return v[keep], None
    if missing.any():
        raise ValueError("some values name an expert replicate and some do not: a method's "
                         "runs are either all nested in experts or none")
    return v[keep], (g if np.unique(g).size > 1 else None)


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


def weighted_statistic(values: np.ndarray, counts: np.ndarray, name: str) -> np.ndarray:
    """``name`` (mean or IQM) of each resample, the values taken ``counts`` times each: the
    same as the statistic of the expanded sample (the IQM trims ``int(n / 4)`` from each end,
    as ``scipy.stats.trim_mean``)."""
    statistic_function(name)  # the name's check
    order = np.argsort(values, kind="stable")
    v, c = values[order], counts[:, order]
    total = c.sum(axis=1)
    if name == "mean":
        return c @ v / total
    low = np.floor(total * 0.25).astype(np.int64)
    high = total - low
    upto = np.cumsum(c, axis=1)
    kept = np.clip(np.minimum(upto, high[:, None]) - np.maximum(upto - c, low[:, None]), 0, None)
    return kept @ v / (high - low)


def _percentile_interval(statistics: np.ndarray, settings: Bootstrap) -> tuple:
    alpha = 1.0 - settings.confidence
    low, high = np.percentile(statistics, [100 * alpha / 2, 100 * (1 - alpha / 2)], axis=0)
    return low, high


def _bootstrap(samples: tuple[np.ndarray, ...], function, settings: Bootstrap,
               axis: int = -1) -> tuple[float, float] | tuple[np.ndarray, np.ndarray]:
    result = _scipy_stats().bootstrap(samples, function, n_resamples=settings.resamples,
                                     confidence_level=settings.confidence,
                                     method="percentile", vectorized=True, paired=False,
                                     axis=axis, batch=1000,
                                     rng=np.random.default_rng(settings.seed))
    return result.confidence_interval.low, result.confidence_interval.high


def _nested_counts(settings: Bootstrap, *samples) -> list[np.ndarray]:
    """Resample counts of each (values, groups) sample, independently, from one seeded stream."""
    rng = np.random.default_rng(settings.seed)
    return [resample_counts(v.size, g, settings.resamples, rng) for v, g in samples]


def estimate(values, settings: Bootstrap, statistic: str = "iqm", groups=None) -> Estimate:
    """Mean, IQM and the bootstrap CI of ``statistic`` over the runs' ``values``; ``groups``:
    the expert replicate of each run (two-level bootstrap), None for independent runs."""
    v, g = sample(values, groups)
    f = statistic_function(statistic)
    if v.size == 0:
        return Estimate(point=np.nan, low=np.nan, high=np.nan)
    if v.size < 2:
        low, high = np.nan, np.nan
    elif g is None:
        low, high = _bootstrap((v,), f, settings)
    else:
        (c,) = _nested_counts(settings, (v, g))
        low, high = _percentile_interval(weighted_statistic(v, c, statistic), settings)
    return Estimate(point=float(f(v)), low=float(low), high=float(high), n=int(v.size),
                    mean=float(v.mean()), iqm=float(iqm(v)))


def difference(a, b, settings: Bootstrap, statistic: str = "iqm", groups_a=None,
               groups_b=None) -> Interval:
    """``statistic(a) - statistic(b)`` with a CI, each method's runs resampled on their own, at
    their own levels (``groups_a``, ``groups_b``: as in :func:`estimate`)."""
    (a, ga), (b, gb) = sample(a, groups_a), sample(b, groups_b)
    f = statistic_function(statistic)
    if a.size == 0 or b.size == 0:
        return Interval(np.nan, np.nan, np.nan)
    point = float(f(a) - f(b))
    if a.size < 2 or b.size < 2:
        return Interval(point, np.nan, np.nan)
    if ga is None and gb is None:
        def diff(x, y, axis=-1):
            return f(x, axis=axis) - f(y, axis=axis)

        low, high = _bootstrap((a, b), diff, settings)
    else:
        ca, cb = _nested_counts(settings, (a, ga), (b, gb))
        low, high = _percentile_interval(weighted_statistic(a, ca, statistic)
                                         - weighted_statistic(b, cb, statistic), settings)
    return Interval(point, float(low), float(high))


def _p_improvement(x, y, axis=-1):
    """P(X > Y) + P(X = Y) / 2 for one run of each, from the Mann-Whitney U statistic."""
    u = _scipy_stats().mannwhitneyu(x, y, axis=axis, method="asymptotic").statistic
    return u / (x.shape[axis] * y.shape[axis])


def probability_of_improvement(a, b, settings: Bootstrap, groups_a=None,
                               groups_b=None) -> Interval:
    """Probability that a random seed of ``a`` scores above one of ``b`` (larger is better;
    ties count half), with its bootstrap CI (rliable's ``probability_of_improvement``; groups
    as in :func:`difference`)."""
    (a, ga), (b, gb) = sample(a, groups_a), sample(b, groups_b)
    if a.size == 0 or b.size == 0:
        return Interval(np.nan, np.nan, np.nan)
    point = float(_p_improvement(a, b))
    if a.size < 2 or b.size < 2:
        return Interval(point, np.nan, np.nan)
    if ga is None and gb is None:
        low, high = _bootstrap((a, b), _p_improvement, settings)
    else:
        ca, cb = _nested_counts(settings, (a, ga), (b, gb))
        wins = (a[:, None] > b[None, :]) + 0.5 * (a[:, None] == b[None, :])
        p = np.einsum("ri,ij,rj->r", ca, wins, cb) / (ca.sum(axis=1) * cb.sum(axis=1))
        low, high = _percentile_interval(p, settings)
    return Interval(point, float(low), float(high))


def band(matrix, settings: Bootstrap, groups=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``matrix`` (seeds, points): the mean over seeds and its bootstrap CI
    (NaN bounds with fewer than two seeds; ``groups``: each seed's expert replicate, as in
    :func:`estimate`)."""
    m = np.asarray(matrix, dtype=float)
    mean = m.mean(axis=0)
    if m.shape[0] < 2:
        nan = np.full_like(mean, np.nan)
        return mean, nan, nan
    _, g = sample(np.zeros(m.shape[0]), groups)
    if g is None:
        low, high = _bootstrap((m,), _mean, settings, axis=0)
    else:
        (c,) = _nested_counts(settings, (m[:, 0], g))
        low, high = _percentile_interval(c @ m / c.sum(axis=1)[:, None], settings)
    return mean, np.asarray(low), np.asarray(high)
