"""The one evaluator of policies in other worlds (auvpaper.eval.worlds): rows, examples, tables."""

import numpy as np
import pandas as pd
import pytest
import torch

from auvpaper.config import load_config
from auvpaper.eval import worlds as w
from auvpaper.rl.policy import build_policy


@pytest.fixture(scope="module")
def setting():
    cfg = load_config()
    models = [build_policy(cfg, generator=torch.Generator().manual_seed(k)) for k in range(3)]
    return cfg, {("a", 1): models[0], ("a", 2): models[1], ("b", 5): models[2]}


def _lengths(eps, world):
    return [({}, {"length": float(np.mean([e.length for e in eps]))})]


def test_rows_carry_the_worlds_labels_and_examples_come_from_each_methods_first_seed(setting):
    cfg, policies = setting
    worlds = [w.World(cfg, 2, 7, "original", labels={"task": "original", "level": 1}),
              w.World(cfg, 2, 8, "dense_closure", labels={"task": "dense_closure", "level": 2},
                      example={"task": "dense_closure"})]
    rows, shown = w.evaluate(policies, worlds, _lengths, greedy=True)
    assert list(rows.columns) == ["method", "seed", "task", "level", "episodes", "greedy",
                                  "length"]
    assert list(zip(rows.method, rows.seed, rows.level, strict=True)) == [
        ("a", 1, 1), ("a", 2, 1), ("b", 5, 1), ("a", 1, 2), ("a", 2, 2), ("b", 5, 2)]
    assert [label for label, _ in shown] == [
        {"method": "a", "seed": 1, "task": "dense_closure"},
        {"method": "b", "seed": 5, "task": "dense_closure"}]
    assert all(e.index == 0 for _, e in shown)


def test_a_run_scores_the_same_alone_as_among_others(setting):
    cfg, policies = setting
    world = [w.World(cfg, 3, 9, "dense_closure", labels={"task": "dense_closure"})]
    together, _ = w.evaluate(policies, world, _lengths, greedy=True)
    alone, _ = w.evaluate({("a", 2): policies[("a", 2)]}, world, _lengths, greedy=True)
    pd.testing.assert_frame_equal(together[together.seed == 2].reset_index(drop=True), alone)


def test_the_ci_table_is_the_mean_over_seeds_with_describe_between_keys_and_metrics():
    cfg = load_config()
    rows = pd.DataFrame({"method": ["ippo"] * 4, "seed": [1, 2, 3, 4],
                         "task": ["original", "original", "continuous", "continuous"],
                         "x": [0.0, 1.0, 2.0, 4.0]})
    t = w.ci_table(cfg, w.with_all_tasks(rows, ["method", "seed"], ["x"]), ["method", "task"],
                   ["x"], describe=lambda key, g: {"note": key["task"], "seeds": len(g)})
    t = w.sort_by_task(t, ["method", "task"], cfg.evaluation.tasks)
    assert list(t.columns) == ["method", "task", "note", "seeds", "x", "x_low", "x_high"]
    assert list(t.task) == ["original", "continuous", w.ALL_TASKS]
    assert t.x.tolist() == [0.5, 3.0, pytest.approx(1.75)]
    assert (t.x_low <= t.x).all() and (t.x <= t.x_high).all()


def test_rates_in_ci_tables_carry_the_episodes_binomial_noise():
    """Every seed at 16/16 successes: not an interval of zero width at 100 % (a run at 16/16
    is not certainty), while a metric that is no rate keeps the seeds' spread only."""
    from auvpaper.config import load_config
    from auvpaper.eval.worlds import ALL_TASKS, ci_table, with_all_tasks

    rows = pd.DataFrame({"method": "ippo", "seed": [1, 2, 3] * 2, "task": ["a"] * 3 + ["b"] * 3,
                         "episodes": 16, "success_rate": 1.0, "mean_tracking_error": 0.2})
    every = with_all_tasks(rows, ["method", "seed"], ["success_rate", "mean_tracking_error"])
    assert (every[every.task == ALL_TASKS].episodes == 32).all()  # both tasks' episodes
    table = ci_table(load_config(), every, ["method", "task"],
                     ["success_rate", "mean_tracking_error"]).set_index("task")
    assert (table.success_rate == 1.0).all() and (table.success_rate_high == 1.0).all()
    assert (table.success_rate_low < 1.0).all()
    assert table.loc["a", "success_rate_low"] < table.loc[ALL_TASKS, "success_rate_low"]
    assert table.mean_tracking_error_low.to_numpy() == pytest.approx(0.2)
