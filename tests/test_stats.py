"""Interval estimates over seeds (auvpaper.eval.stats) against values known by hand."""

import numpy as np
import pytest

from auvpaper.eval.stats import (
    Bootstrap,
    band,
    difference,
    estimate,
    iqm,
    probability_of_improvement,
    statistic_function,
)

B = Bootstrap(resamples=2000, seed=3)


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm(np.array([0.0, 1, 2, 3, 4, 5, 6, 100])) == pytest.approx(3.5)  # mean of 2..5


def test_estimate_has_mean_iqm_and_a_reproducible_ci_around_it():
    v = np.array([1.0, 2, 3, 4, 5, 6, 7, 8, 9, 50])
    e = estimate(v, B)
    assert (e.n, e.mean, e.iqm, e.point) == (10, 9.5, iqm(v), iqm(v))
    assert e.low < e.point < e.high
    assert estimate(v, B) == e  # seeded
    assert estimate(v, Bootstrap(2000, seed=4)) != e
    m = estimate(v, B, statistic="mean")
    assert m.point == 9.5 and m.high > e.high  # the outlier widens the mean's CI


def test_constant_values_give_a_zero_width_ci_and_one_value_none():
    assert estimate([2.0, 2.0, 2.0], B).low == estimate([2.0, 2.0, 2.0], B).high == 2.0
    one = estimate([2.0], B)
    assert one.point == 2.0 and np.isnan(one.low) and np.isnan(one.high)
    assert estimate([np.nan, np.nan], B).n == 0


def test_difference_and_probability_of_improvement():
    a, b = np.arange(10.0) + 100, np.arange(10.0)
    d = difference(a, b, B)
    assert d.point == pytest.approx(100.0) and d.low > 90
    p = probability_of_improvement(a, b, B)
    assert (p.point, p.low, p.high) == (1.0, 1.0, 1.0)
    same = probability_of_improvement(b, b, B)
    assert same.point == 0.5 and same.low < 0.5 < same.high
    # half the pairs above, half below, ties count half: P = 0.5 exactly
    assert probability_of_improvement([1.0, 3.0], [2.0, 2.0], B).point == 0.5


def test_ci_covers_the_true_mean_at_about_the_stated_rate():
    rng = np.random.default_rng(0)
    covered = 0
    for k in range(200):
        e = estimate(rng.normal(0, 1, 10), Bootstrap(500, seed=k), "mean")
        covered += e.low < 0 < e.high
    assert 0.85 <= covered / 200 <= 0.99  # percentile CIs undercover a little


def test_band_is_a_per_column_mean_and_ci():
    m = np.array([[0.0, 10.0], [2.0, 10.0], [4.0, 10.0]])
    mean, low, high = band(m, B)
    np.testing.assert_allclose(mean, [2.0, 10.0])
    assert low[0] < 2.0 < high[0] and low[1] == high[1] == 10.0
    assert np.isnan(band(m[:1], B)[1]).all()


def test_unknown_statistic_is_named():
    with pytest.raises(ValueError, match="unknown statistic 'median'"):
        statistic_function("median")
