"""Interval estimates over seeds (Agarwal et al. 2021, "Deep RL at the edge of the statistical
precipice"): mean and interquartile mean (IQM), percentile bootstrap 95 % confidence intervals,
the CI of a difference between two methods, and the probability of improvement with its CI.

The seeds are the unit of replication: every statistic here takes one value per seed (one task
at a time, so rliable's stratified bootstrap over runs x tasks is a plain bootstrap over seeds;
two methods are resampled independently, like rliable's ``StratifiedIndependentBootstrap``).

The resampling is ``scipy.stats.bootstrap`` (percentile method, rliable's default) with a seeded
``numpy.random.Generator``, so the same values give the same intervals. rliable itself is not
used: version 1.2.0 needs ``arch < 8``, which fails on import with pandas 3, and its resampling
draws from numpy's global random state whatever ``random_state`` it is given.

A statistic of fewer than two values has no interval (NaN bounds): one seed cannot show spread.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.stats

from auvpaper.config import Bootstrap  # config key claims.bootstrap

STATISTICS = ("iqm", "mean")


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
    return scipy.stats.trim_mean(values, proportiontocut=0.25, axis=axis)


def _mean(values, axis: int = -1):
    return np.mean(values, axis=axis)


def statistic_function(name: str):
    """The aggregate called ``name`` (``iqm`` or ``mean``), vectorised over an axis."""
    if name not in STATISTICS:
        raise ValueError(f"unknown statistic {name!r} (claims.statistic; one of {STATISTICS})")
    return iqm if name == "iqm" else _mean


def finite(values) -> np.ndarray:
    """The finite values of a 1-D sequence, as floats."""
    v = np.asarray(values, dtype=float).ravel()
    return v[np.isfinite(v)]


def _bootstrap(samples: tuple[np.ndarray, ...], function, settings: Bootstrap,
               axis: int = -1) -> tuple[float, float] | tuple[np.ndarray, np.ndarray]:
    result = scipy.stats.bootstrap(samples, function, n_resamples=settings.resamples,
                                   confidence_level=settings.confidence, method="percentile",
                                   vectorized=True, paired=False, axis=axis, batch=1000,
                                   rng=np.random.default_rng(settings.seed))
    return result.confidence_interval.low, result.confidence_interval.high


def estimate(values, settings: Bootstrap, statistic: str = "iqm") -> Estimate:
    """Mean, IQM and the bootstrap CI of ``statistic`` over the seeds' ``values``."""
    v = finite(values)
    f = statistic_function(statistic)
    if v.size == 0:
        return Estimate(point=np.nan, low=np.nan, high=np.nan)
    low, high = (np.nan, np.nan) if v.size < 2 else _bootstrap((v,), f, settings)
    return Estimate(point=float(f(v)), low=float(low), high=float(high), n=int(v.size),
                    mean=float(v.mean()), iqm=float(iqm(v)))


def difference(a, b, settings: Bootstrap, statistic: str = "iqm") -> Interval:
    """``statistic(a) - statistic(b)`` with a CI, each method's seeds resampled on their own."""
    a, b = finite(a), finite(b)
    f = statistic_function(statistic)
    if a.size == 0 or b.size == 0:
        return Interval(np.nan, np.nan, np.nan)
    point = float(f(a) - f(b))
    if a.size < 2 or b.size < 2:
        return Interval(point, np.nan, np.nan)

    def diff(x, y, axis=-1):
        return f(x, axis=axis) - f(y, axis=axis)

    low, high = _bootstrap((a, b), diff, settings)
    return Interval(point, float(low), float(high))


def _p_improvement(x, y, axis=-1):
    """P(X > Y) + P(X = Y) / 2 for one run of each, from the Mann-Whitney U statistic."""
    u = scipy.stats.mannwhitneyu(x, y, axis=axis, method="asymptotic").statistic
    return u / (x.shape[axis] * y.shape[axis])


def probability_of_improvement(a, b, settings: Bootstrap) -> Interval:
    """Probability that a random seed of ``a`` scores above one of ``b`` (larger is better;
    ties count half), with its bootstrap CI (rliable's ``probability_of_improvement``)."""
    a, b = finite(a), finite(b)
    if a.size == 0 or b.size == 0:
        return Interval(np.nan, np.nan, np.nan)
    point = float(_p_improvement(a, b))
    if a.size < 2 or b.size < 2:
        return Interval(point, np.nan, np.nan)
    low, high = _bootstrap((a, b), _p_improvement, settings)
    return Interval(point, float(low), float(high))


def band(matrix, settings: Bootstrap) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``matrix`` (seeds, points): the mean over seeds and its bootstrap CI
    (NaN bounds with fewer than two seeds)."""
    m = np.asarray(matrix, dtype=float)
    mean = m.mean(axis=0)
    if m.shape[0] < 2:
        nan = np.full_like(mean, np.nan)
        return mean, nan, nan
    low, high = _bootstrap((m,), _mean, settings, axis=0)
    return mean, np.asarray(low), np.asarray(high)
