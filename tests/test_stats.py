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
    resample_counts,
    sample,
    statistic_function,
    weighted_statistic,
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


# ---------------------------------------------------------------- runs nested in experts

EXPERT_OF_SEED = np.arange(1, 11) % 3  # seeds 1-10 over three replicates, as the study assigns


def test_weighted_statistics_equal_the_statistic_of_the_expanded_sample():
    rng = np.random.default_rng(0)
    v = rng.normal(size=7)
    counts = rng.integers(0, 4, size=(50, 7))
    counts[:, 0] += 1  # no empty resample
    for name, f in (("mean", np.mean), ("iqm", iqm)):
        got = weighted_statistic(v, counts, name)
        want = [f(np.repeat(v, c)) for c in counts]
        np.testing.assert_allclose(got, want, rtol=1e-12)


def test_two_level_resamples_draw_whole_experts_then_their_seeds():
    rng = np.random.default_rng(1)
    groups = np.array([0, 0, 0, 1, 1, 2], dtype=float)
    c = resample_counts(6, groups, 4000, rng)
    # each resample draws three experts, each with its own number of seeds
    per_expert = np.stack([c[:, groups == k].sum(axis=1) for k in (0, 1, 2)], axis=1)
    assert set(np.unique(per_expert[:, 0])) <= {0, 3, 6, 9}
    assert set(np.unique(per_expert[:, 2])) <= {0, 1, 2, 3}
    # an expert is left out of about (2/3)^3 of the resamples
    assert abs((per_expert[:, 1] == 0).mean() - (2 / 3) ** 3) < 0.03
    flat = resample_counts(6, None, 10, rng)
    assert (flat.sum(axis=1) == 6).all()


def _coverage(between_sd: float, nested: bool, experts: int = 3, studies: int = 300
              ) -> tuple[float, float]:
    """Share of simulated studies whose 95 % interval of the mean covers the true mean (0), and
    the intervals' mean width: ten seeds, seed s learning from expert s mod ``experts``, each
    expert offset by N(0, between_sd), seeds N(0, 1)."""
    rng = np.random.default_rng(7)
    settings = Bootstrap(resamples=1000, seed=0)
    groups = np.arange(1, 11) % experts
    covered, width = 0, 0.0
    for _ in range(studies):
        values = rng.normal(0, between_sd, size=experts)[groups] + rng.normal(0, 1, size=10)
        e = estimate(values, settings, "mean", groups=groups if nested else None)
        covered += e.low <= 0 <= e.high
        width += e.high - e.low
    return covered / studies, width / studies


def test_the_two_level_interval_covers_where_the_flat_one_does_not():
    """A large between-expert variance (sd 3, seeds sd 1): the flat bootstrap over seeds
    covers the true mean in 60 % of studies with three experts, the two-level one in 77 %, and
    with five experts 68 % against 84 %. Neither reaches 95 %: a bootstrap over three or five
    experts cannot see their spread well (docs/evaluation.md, "What is resampled")."""
    for experts, nested_at_least, flat_at_most in ((3, 0.72, 0.65), (5, 0.80, 0.72)):
        nested, flat = _coverage(3.0, True, experts)[0], _coverage(3.0, False, experts)[0]
        assert nested >= nested_at_least and flat <= flat_at_most, (experts, nested, flat)
        assert nested - flat >= 0.1


def test_without_between_expert_variance_the_two_intervals_agree():
    """No between-expert variance: both cover (the percentile bootstrap's 87 % at ten seeds,
    the two-level one a little more, being up to a quarter wider); with one expert per seed
    the two are the same bootstrap."""
    (nested, wide), (flat, narrow) = _coverage(0.0, True), _coverage(0.0, False)
    assert nested >= 0.85 and flat >= 0.83 and 1.0 <= wide / narrow < 1.35
    v = np.random.default_rng(2).normal(size=10)
    settings = Bootstrap(resamples=4000, seed=0)
    a = estimate(v, settings, "mean")
    b = estimate(v, settings, "mean", groups=np.arange(10))
    assert a.point == b.point and abs((b.high - b.low) / (a.high - a.low) - 1) < 0.1


def test_a_method_without_experts_keeps_the_plain_bootstrap():
    v = np.arange(10.0)
    assert estimate(v, B, groups=[np.nan] * 10) == estimate(v, B)
    assert difference(v, v + 1, B, groups_a=[None] * 10) == difference(v, v + 1, B)
    assert sample(v, [np.nan] * 10)[1] is None
    assert estimate(v, B, groups=[4] * 10) == estimate(v, B)  # one expert: no expert level
    with pytest.raises(ValueError, match="some values name an expert replicate"):
        estimate(v, B, groups=[0, 1] + [np.nan] * 8)
    with pytest.raises(ValueError, match="10 values but 3 replicates"):
        estimate(v, B, groups=[0, 1, 2])


def test_a_difference_of_two_nested_methods_resamples_both_at_both_levels():
    rng = np.random.default_rng(5)
    offsets = np.array([-2.0, 0.0, 2.0])
    a = offsets[EXPERT_OF_SEED] + rng.normal(0, 0.1, 10)
    b = offsets[EXPERT_OF_SEED] + rng.normal(0, 0.1, 10) - 1.0
    settings = Bootstrap(resamples=4000, seed=0)
    flat = difference(a, b, settings, "mean")
    one = difference(a, b, settings, "mean", groups_a=EXPERT_OF_SEED)
    both = difference(a, b, settings, "mean", EXPERT_OF_SEED, EXPERT_OF_SEED)
    assert flat.point == one.point == both.point
    # each nested side adds its experts' spread: the intervals widen in that order
    assert (flat.high - flat.low) < (one.high - one.low) < (both.high - both.low)
    p = probability_of_improvement(a, b, settings, EXPERT_OF_SEED, EXPERT_OF_SEED)
    assert p.low < p.point < p.high
    assert p.point == probability_of_improvement(a, b, settings).point


def test_a_band_of_nested_seeds_is_wider_than_the_flat_band():
    rng = np.random.default_rng(6)
    m = np.array([-3.0, 0.0, 3.0])[EXPERT_OF_SEED][:, None] + rng.normal(0, 0.2, (10, 4))
    mean, low, high = band(m, B)
    mean2, low2, high2 = band(m, B, groups=EXPERT_OF_SEED)
    np.testing.assert_array_equal(mean, mean2)
    assert ((high2 - low2) > (high - low)).all()
