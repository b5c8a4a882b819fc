"""The design calculation (auvpaper.eval.design) on benchmark rows known by hand."""

import math

import pandas as pd
import pytest

from auvpaper.eval.design import optimal_seeds_per_expert, stage_costs, variance_of_mean


def _jobs():
    rows = [("train_expert/seeds0-4", "train_expert", 500.0),
            ("train_expert/seeds5-9", "train_expert", 500.0),
            *[(f"select_experts/e{k}", "select_experts", 10.0) for k in range(10)],
            *[(f"export_demos/e{k}_optimal", "export_demos", 1.0) for k in range(10)],
            ("train/magail_optimal_seeds1-10", "train", 1000.0),
            ("train/bc_seeds1-5", "train", 50.0), ("train/bc_seeds6-10", "train", 50.0),
            ("evaluate/magail_optimal_seeds1-10", "evaluate", 100.0),
            ("train/ippo_seeds1-10", "train", 900.0)]  # no expert: not a seed's imitation cost
    return pd.DataFrame(rows, columns=["job", "rule", "cpu_s"]).assign(wall_s=1.0)


def test_stage_costs_per_expert_and_per_imitation_seed():
    c = stage_costs(_jobs(), experts=10, imitation=["magail_optimal", "bc"])
    assert c["c_expert"] == pytest.approx((1000 + 100 + 10) / 10)
    assert c["per_method"] == {"magail_optimal": pytest.approx(110.0), "bc": pytest.approx(10.0)}
    assert c["c_seed"] == pytest.approx(120.0)
    with pytest.raises(ValueError, match="magail_uniform"):
        stage_costs(_jobs(), 10, ["magail_uniform"])


def test_the_optimum_and_the_variance():
    assert optimal_seeds_per_expert(400.0, 100.0, 1.0) == pytest.approx(2.0)
    assert optimal_seeds_per_expert(100.0, 100.0, 2.0) == pytest.approx(0.5)
    assert variance_of_mean(10, 1, 1.0, 1.0) == pytest.approx(0.2)
    assert variance_of_mean(3, 10 / 3, 1.0, 1.0) == pytest.approx(1 / 3 + 0.1)
    assert not math.isnan(optimal_seeds_per_expert(1.0, 1.0, 1e-3))
    with pytest.raises(ValueError, match="ratio must be > 0"):
        optimal_seeds_per_expert(1.0, 1.0, 0.0)


def test_variance_components_recover_known_spreads():
    import numpy as np

    from auvpaper.eval.design import variance_components

    rng = np.random.default_rng(0)
    groups = np.repeat(np.arange(400), 3)
    values = rng.normal(0, 2.0, 400)[groups] + rng.normal(0, 1.0, groups.size)
    between, within = variance_components(values, groups)
    assert between == pytest.approx(2.0, rel=0.1) and within == pytest.approx(1.0, rel=0.05)
    assert variance_components([1.0, 1.0, 2.0, 2.0], [0, 0, 1, 1]) == (pytest.approx(
        np.sqrt(0.5)), 0.0)
    with pytest.raises(ValueError, match="two groups"):
        variance_components([1.0, 2.0], [0, 1])
