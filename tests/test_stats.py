"""Interval estimates over seeds (auvpaper.eval.stats) against values known by hand, and their
coverage on simulated studies (auvpaper.eval.coverage, seeded)."""

import numpy as np
import pytest
import scipy.stats

from auvpaper.eval.coverage import Design, simulate
from auvpaper.eval.stats import (
    Bootstrap,
    band,
    difference,
    estimate,
    influence,
    iqm,
    minimum_detectable_effect,
    probability_of_improvement,
    resample_counts,
    sample,
    statistic_function,
)

B = Bootstrap(resamples=2000, seed=3)


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm(np.array([0.0, 1, 2, 3, 4, 5, 6, 100])) == pytest.approx(3.5)  # mean of 2..5


def test_estimate_of_independent_runs_is_the_t_interval_of_the_mean():
    v = np.array([1.0, 2, 3, 4, 5, 6, 7, 8, 9, 50])
    m = estimate(v, B, statistic="mean")
    want = scipy.stats.t.interval(0.95, 9, loc=v.mean(), scale=scipy.stats.sem(v))
    assert (m.n, m.mean, m.iqm, m.point, m.df) == (10, 9.5, iqm(v), 9.5, 9)
    np.testing.assert_allclose([m.low, m.high], want, rtol=1e-12)
    e = estimate(v, B)
    assert e.point == iqm(v) and e.low < e.point < e.high
    assert m.high > e.high  # the outlier widens the mean's CI, not the IQM's


def test_the_iqm_interval_is_tukey_mclaughlins():
    """Winsorized at the IQM's cut (2 of 10 each end), SE = s_w / ((1 - 2 x 0.25) sqrt(n)),
    t with h - 1 = 5 degrees of freedom (Wilcox's trimci)."""
    v = np.array([3.0, 1, 4, 1, 5, 9, 2, 6, 5, 3])
    s = np.sort(v)
    w = np.clip(v, s[2], s[7])
    se = np.std(w, ddof=1) / (0.5 * np.sqrt(10))
    e = estimate(v, B, "iqm")
    assert e.df == 5 and e.se == pytest.approx(se)
    assert e.high - e.point == pytest.approx(scipy.stats.t.ppf(0.975, 5) * se)
    assert influence(v, "iqm").sum() == pytest.approx(0.0, abs=1e-12)


def test_constant_values_give_a_zero_width_ci_and_one_value_none():
    assert estimate([2.0, 2.0, 2.0], B).low == estimate([2.0, 2.0, 2.0], B).high == 2.0
    one = estimate([2.0], B)
    assert one.point == 2.0 and np.isnan(one.low) and np.isnan(one.high)
    assert estimate([np.nan, np.nan], B).n == 0


def test_every_run_at_100_of_100_is_not_certainty():
    for statistic in ("mean", "iqm"):
        e = estimate(np.ones(10), B, statistic, episodes=100)
        assert e.point == e.high == 1.0 and 0.98 < e.low < 1.0, statistic
    few = estimate(np.ones(10), B, "mean", episodes=10)
    assert few.low < estimate(np.ones(10), B, "mean", episodes=100).low  # fewer episodes
    zero = estimate(np.zeros(10), B, "mean", episodes=100)
    assert zero.low == 0.0 < zero.high
    d = difference(np.ones(10), np.ones(10), B, "mean", episodes=100)
    assert d.point == 0 and d.low < 0 < d.high
    with pytest.raises(ValueError, match="success rates must lie in"):
        estimate([50.0, 100.0], B, episodes=100)
    with pytest.raises(ValueError, match="positive counts"):
        estimate([0.5, 1.0], B, episodes=0)


def test_difference_and_probability_of_improvement():
    a, b = np.arange(10.0) + 100, np.arange(10.0)
    d = difference(a, b, B)
    assert d.point == pytest.approx(100.0) and d.low > 90
    p = probability_of_improvement(a, b, B)
    assert p.point == 1.0 == p.high and 0.8 < p.low < 1.0  # ten seeds: not certainty
    same = probability_of_improvement(b, b, B)
    assert same.point == 0.5 and same.low < 0.5 < same.high
    # half the pairs above, half below, ties count half: P = 0.5 exactly
    assert probability_of_improvement([1.0, 3.0], [2.0, 2.0], B).point == 0.5


def test_probability_of_improvement_covers_at_ten_paired_units():
    """Simulated paired studies (ten units, a unit effect shared by both sides, run noise on
    each; true P = Phi(shift / 2)): the interval covers at least 93 % at a true 0.5 and 0.93
    (a percentile bootstrap covered 0.92 and 0.82), and never has zero width."""
    rng = np.random.default_rng(11)
    settings = Bootstrap(resamples=1000, seed=0)
    units = np.arange(10)
    for shift in (0.0, 3.0):
        true = float(scipy.stats.norm.cdf(shift / 2))
        hits = widths = 0
        for _ in range(300):
            u = rng.normal(size=10)
            p = probability_of_improvement(shift + u + rng.normal(size=10), u + rng.normal(size=10),
                                           settings, pairs_a=units, pairs_b=units)
            hits += p.low <= true <= p.high
            widths += p.high > p.low
        assert hits / 300 >= 0.93 and widths == 300, (true, hits)


def test_a_paired_difference_is_the_t_interval_of_the_seeds_differences():
    rng = np.random.default_rng(4)
    shared = rng.normal(0, 3, 10)
    a, b = shared + rng.normal(0, 0.1, 10) + 1.0, shared + rng.normal(0, 0.1, 10)
    seeds = np.arange(1, 11)
    order = rng.permutation(10)  # the pairing is by seed, not by position
    d = difference(a, b[order], B, "mean", pairs_a=seeds, pairs_b=seeds[order])
    diff = a - b
    want = scipy.stats.t.interval(0.95, 9, loc=diff.mean(), scale=scipy.stats.sem(diff))
    np.testing.assert_allclose([d.low, d.high], want, rtol=1e-10)
    unpaired = difference(a, b, B, "mean")
    assert unpaired.point == pytest.approx(d.point)
    assert d.high - d.low < (unpaired.high - unpaired.low) / 10  # the shared spread is gone
    # other seeds on one side: the two are independent, not paired
    assert difference(a, b, B, "mean", pairs_a=seeds, pairs_b=seeds + 10) == unpaired
    p = probability_of_improvement(a, b, B, pairs_a=seeds, pairs_b=seeds)
    assert 0 <= p.low <= p.point <= p.high <= 1


def test_unpaired_differences_take_welch_satterthwaite_degrees_of_freedom():
    a, b = np.arange(10.0), np.arange(10.0) * 3
    d = difference(a, b, B, "mean")
    va, vb = np.var(a, ddof=1) / 10, np.var(b, ddof=1) / 10
    assert d.df == pytest.approx((va + vb) ** 2 / (va ** 2 / 9 + vb ** 2 / 9))
    assert d.se == pytest.approx(np.sqrt(va + vb))


def test_minimum_detectable_effect_is_about_2_8_standard_errors():
    d = difference(np.arange(30.0), np.arange(30.0) + 1, B, "mean")
    assert minimum_detectable_effect(d, 0.95) / d.se == pytest.approx(2.8, abs=0.1)
    assert np.isnan(minimum_detectable_effect(estimate([1.0], B), 0.95))


def test_band_is_a_per_column_mean_and_ci():
    m = np.array([[0.0, 10.0], [2.0, 10.0], [4.0, 10.0]])
    mean, low, high = band(m, B)
    np.testing.assert_allclose(mean, [2.0, 10.0])
    e = estimate(m[:, 0], B, "mean")
    np.testing.assert_allclose([low[0], high[0]], [e.low, e.high])
    assert low[1] == high[1] == 10.0
    assert np.isnan(band(m[:1], B)[1]).all()


def test_unknown_statistic_is_named():
    with pytest.raises(ValueError, match="unknown statistic 'median'"):
        statistic_function("median")


# ---------------------------------------------------------------- runs nested in experts

EXPERT_OF_SEED = np.arange(1, 11) % 3  # seeds 1-10 over three replicates


def test_two_level_resamples_draw_whole_experts_then_their_seeds():
    rng = np.random.default_rng(1)
    groups = np.array([0, 0, 0, 1, 1, 2], dtype=float)
    c = resample_counts(6, groups, 4000, rng)
    per_expert = np.stack([c[:, groups == k].sum(axis=1) for k in (0, 1, 2)], axis=1)
    assert set(np.unique(per_expert[:, 0])) <= {0, 3, 6, 9}
    assert set(np.unique(per_expert[:, 2])) <= {0, 1, 2, 3}
    assert abs((per_expert[:, 1] == 0).mean() - (2 / 3) ** 3) < 0.03
    flat = resample_counts(6, None, 10, rng)
    assert (flat.sum(axis=1) == 6).all()


def test_nested_runs_take_the_t_interval_of_the_experts_with_k_minus_1_df():
    """Balanced: the pooled mean's interval is the t-interval of the three experts' means."""
    rng = np.random.default_rng(5)
    groups = np.repeat([0, 1, 2], 3)
    v = np.array([-2.0, 0.0, 2.0])[groups] + rng.normal(0, 0.1, 9)
    e = estimate(v, B, "mean", groups=groups)
    means = np.array([v[groups == k].mean() for k in range(3)])
    want = scipy.stats.t.interval(0.95, 2, loc=means.mean(), scale=scipy.stats.sem(means))
    np.testing.assert_allclose([e.low, e.high], want, rtol=1e-10)
    flat = estimate(v, B, "mean")
    assert e.df == 2 and (e.high - e.low) > 2 * (flat.high - flat.low)


def test_a_method_without_experts_takes_its_seeds_as_units():
    v = np.arange(10.0)
    assert estimate(v, B, groups=[np.nan] * 10) == estimate(v, B)
    assert difference(v, v + 1, B, groups_a=[None] * 10) == difference(v, v + 1, B)
    assert sample(v, [np.nan] * 10)[1] is None
    assert estimate(v, B, groups=[4] * 10) == estimate(v, B)  # one expert: seeds are the units
    assert estimate(v, B, groups=np.arange(10)) == estimate(v, B)  # one seed per expert
    with pytest.raises(ValueError, match="some values name an expert replicate"):
        estimate(v, B, groups=[0, 1] + [np.nan] * 8)
    with pytest.raises(ValueError, match="10 values but 3 replicates"):
        estimate(v, B, groups=[0, 1, 2])


def test_a_band_of_nested_seeds_is_wider_than_the_flat_band():
    rng = np.random.default_rng(6)
    m = np.array([-3.0, 0.0, 3.0])[EXPERT_OF_SEED][:, None] + rng.normal(0, 0.2, (10, 4))
    mean, low, high = band(m, B)
    mean2, low2, high2 = band(m, B, groups=EXPERT_OF_SEED)
    np.testing.assert_array_equal(mean, mean2)
    assert ((high2 - low2) > (high - low)).all()


# ---------------------------------------------------------------- coverage (issue 45)

STUDIES = 2000  # Monte Carlo s.e. of a 95 % coverage: 0.49 points


@pytest.mark.parametrize("statistic", ["mean", "iqm"])
@pytest.mark.parametrize("ratio", [0.0, 1.0, 3.0])
def test_the_default_design_covers_95_percent(statistic, ratio):
    """Ten experts, one seed each (config.yaml): between / within spread 0, 1 and 3."""
    r = simulate(Design(between=ratio, within=1.0, statistic=statistic, studies=STUDIES))
    assert 0.93 <= r["coverage"] <= 0.97, r


@pytest.mark.parametrize("statistic", ["mean", "iqm"])
def test_success_rates_near_97_percent_cover_95_percent(statistic):
    r = simulate(Design(kind="success", rate=0.97, between=0.5, within=0.5,
                        statistic=statistic, studies=STUDIES))
    assert 0.93 <= r["coverage"] <= 0.97, r


@pytest.mark.parametrize("statistic", ["mean", "iqm"])
@pytest.mark.parametrize("ratio", [0.0, 1.0, 3.0])
def test_three_experts_by_three_seeds_stay_honest_and_wider(statistic, ratio):
    small = simulate(Design(experts=3, seeds_per_expert=3, between=ratio, statistic=statistic,
                            studies=STUDIES))
    assert small["coverage"] >= 0.92, small


def test_a_paired_difference_covers_and_is_narrower_than_the_unpaired():
    r = simulate(Design(paired=True, studies=STUDIES))
    assert 0.93 <= r["coverage"] <= 0.97, r
    assert r["width"] < 0.8 * r["unpaired_width"] and r["unpaired_coverage"] > 0.97


@pytest.mark.parametrize(("paired", "shift"), [(False, 3.0), (False, 0.0), (True, 3.0)])
def test_the_probability_of_improvement_covers_at_the_default_design(paired, shift):
    """Independent sides at a true 0.93 covered 0.84 while the interval counted the 100 pairs of
    ten units as independent comparisons (Newcombe's count: 14-18)."""
    r = simulate(Design(kind="improvement", paired=paired, shift=shift, studies=800))
    assert r["coverage"] >= 0.93 and r["width"] > 0, r


def test_a_design_that_cannot_be_simulated_names_its_option():
    with pytest.raises(ValueError, match="--experts = 0"):
        simulate(Design(experts=0))
    with pytest.raises(ValueError, match="--rate = 1.5"):
        simulate(Design(kind="success", rate=1.5))
    with pytest.raises(ValueError, match="at least 2 runs"):
        simulate(Design(experts=1, seeds_per_expert=1))
