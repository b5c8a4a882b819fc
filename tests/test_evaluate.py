"""Evaluation metrics on hand-made traces, and one real evaluation on the CI config."""

import math

import numpy as np
import pandas as pd
import pytest
import torch

from auvpaper.config import AGENTS, load_config
from auvpaper.data import load_demos
from auvpaper.eval.evaluate import (
    METRIC_COLUMNS,
    episode_metrics,
    evaluate,
    path_length,
    write_evaluation_summary,
)
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.rollout import Episode
from conftest import CI_CONFIG


def test_path_length():
    assert path_length(np.array([[0, 0], [3, 4], [3, 10]])) == pytest.approx(11.0)
    assert path_length(np.zeros((1, 2))) == 0.0


def test_episode_metrics_by_hand():
    t = 4
    obs = np.full((2, t + 1, 8), 25.0)
    obs[0, :, 0] = [0, 1, 2, 1, 0]  # g_L
    obs[0, :, 1] = [0, 0.1, -0.1, 0.1, -0.1]  # a_L
    obs[1, :, 0] = [14, 15, 17, 13, 15]  # g_F
    obs[1, :, 1] = 0.0
    obs[0, 2, 5] = 6.0  # the leader sees an obstacle at 6 m after step 2
    obs[1, 0, 4] = 1.0  # at reset (not after a step): ignored
    pos = np.zeros((2, t + 1, 2))
    pos[:, :, 0] = np.arange(t + 1) * 0.5
    e = Episode(index=0, seed=1, success=True, reasons=["goal"], returns=np.array([3.0, 2.0]),
                length=t, trace={"obs": obs, "position": pos})
    m = episode_metrics(e, 15.0, AGENTS)
    assert m["path_length_leader"] == pytest.approx(2.0)
    assert m["min_obstacle_distance_leader"] == 6.0
    assert m["min_obstacle_distance_follower"] == 25.0
    assert m["mean_follower_distance_error"] == pytest.approx((0 + 2 + 2 + 0) / 4)
    assert m["mean_route_distance_leader"] == pytest.approx((1 + 2 + 1 + 0) / 4)
    assert m["heading_spread_leader"] == pytest.approx(0.1)
    assert m["heading_spread_follower"] == 0.0
    assert m["success"] == 1.0 and m["return_follower"] == 2.0


def test_evaluate_writes_traces_and_metrics(tmp_path):
    config = load_config(CI_CONFIG)
    torch.manual_seed(0)
    model = ActorCritic.from_config(config, 8, (5, 10))
    traces = {task: tmp_path / f"{task}.h5" for task in ("original", "dense_closure")}
    frame = evaluate(config, model, "untrained", 1, traces, tmp_path / "m.csv")
    assert list(frame.columns) == METRIC_COLUMNS and len(frame) == 2
    assert pd.read_csv(tmp_path / "m.csv").task.tolist() == ["original", "dense_closure"]
    d = load_demos(traces["dense_closure"])
    assert d.attrs["kind"] == "evaluation" and d.attrs["task"] == "dense_closure"
    assert d.attrs["greedy"] is False or d.attrs["greedy"] == 0
    assert len(d.lengths) == config.evaluation.episodes
    # the same episode seeds for every task: episode j has the same current everywhere
    o = load_demos(traces["original"])
    assert o.attrs["seed"] == d.attrs["seed"]
    assert not math.isnan(frame.path_length_leader.iloc[0])
    # evaluation traces store floats as evaluation.trace_dtype (float32 by default): the
    # metrics above come from the float64 episodes, before writing
    assert config.evaluation.trace_dtype == "float32" and d.attrs["float_dtype"] == "float32"
    assert d.obs["leader"].dtype == np.float32 and d.rewards["leader"].dtype == np.float32


def test_trace_dtype_is_checked_with_the_config():
    from auvpaper.config import ConfigError, load_config

    with pytest.raises(ConfigError, match="evaluation.trace_dtype"):
        load_config(CI_CONFIG, overrides={"evaluation": {"trace_dtype": "float16"}})


def test_delay_sweep_writes_the_paths_it_is_given(tmp_path, ci_config_for_delay):
    """The rule's outputs name the files (any names); a missing table is an error naming it."""
    from auvpaper.eval.delay import TABLES, delay_sweep

    config = ci_config_for_delay
    torch.manual_seed(0)
    model = ActorCritic.from_config(config, 2 + config.sensors.sectors,
                                    (len(config.actions.leader), len(config.actions.follower)))
    outputs = {name: tmp_path / f"any_{name}_name.csv" for name in TABLES}
    frames = delay_sweep(config, {1: model}, outputs)
    for name in TABLES:
        assert pd.read_csv(outputs[name]).shape == frames[name].shape
    assert sorted(frames["episodes"].delay_s.unique()) == [0.0, 0.6]
    with pytest.raises(ValueError, match=r"missing \['example'\]"):
        delay_sweep(config, {1: model}, {k: v for k, v in outputs.items() if k != "example"})


@pytest.fixture
def ci_config_for_delay():
    return load_config(CI_CONFIG, overrides={"delay_sweep": {"delays": [0.0, 0.6],
                                                             "episodes": 1}})


def test_group_runs_pairs_each_seed_with_its_policy_and_traces():
    from auvpaper.eval.evaluate import group_runs

    tasks = ["original", "dense_closure"]
    finals = [f"results/runs/bc/seed{s}/final.pt" for s in (1, 2, 3)]  # every seed of the method
    metrics = [f"results/eval/bc/seed{s}/metrics.csv" for s in (3, 1)]
    traces = [f"results/eval/bc/seed{s}/{t}.h5" for s in (1, 3) for t in tasks]
    runs = group_runs(finals, metrics, traces, tasks)
    assert [r.seed for r in runs] == [3, 1]
    assert str(runs[0].final) == "results/runs/bc/seed3/final.pt"
    assert str(runs[1].traces["dense_closure"]) == "results/eval/bc/seed1/dense_closure.h5"
    with pytest.raises(ValueError, match="no final.pt of seed 3"):
        group_runs(finals[:2], metrics, traces, tasks)
    with pytest.raises(ValueError, match="seed3/metrics.csv: traces"):
        group_runs(finals, metrics, traces[:-1], tasks)
    with pytest.raises(ValueError, match=r"traces of seeds \[2\] without a metrics.csv"):
        group_runs(finals, metrics, [*traces, "results/eval/bc/seed2/original.h5"], tasks)
    with pytest.raises(ValueError, match="not a run folder"):
        group_runs(finals, ["results/eval/bc/metrics.csv"], traces, tasks)


def test_traces_outgrowing_their_buffers_are_the_same(monkeypatch):
    """A rollout's trace buffers are sized by the time limit and double when an episode is
    longer: sized for 2 steps, every trace comes out as with room to spare."""
    import auvpaper.rl.rollout as ro

    config = load_config(CI_CONFIG)
    torch.manual_seed(0)
    model = ActorCritic.from_config(config, 8, (5, 10))
    roomy = ro.rollout(config, model, 6, seed=3, greedy=False, record=True, num_envs=4)
    small = ro._Traces
    monkeypatch.setattr(ro, "_Traces", lambda out, capacity: small(out, 2))
    tight = ro.rollout(config, model, 6, seed=3, greedy=False, record=True, num_envs=4)
    assert [e.length for e in roomy] == [e.length for e in tight] and roomy[0].length > 4
    for a, b in zip(roomy, tight, strict=True):
        assert sorted(a.trace) == sorted(b.trace)
        for name, value in a.trace.items():
            assert value.dtype == b.trace[name].dtype, name
            np.testing.assert_array_equal(value, b.trace[name], err_msg=name)
        assert a.trace["obs"].shape == (2, a.length + 1, 8)
        assert a.trace["actions"].shape == (2, a.length)


def test_the_evaluation_summary_names_each_runs_expert_replicate(tmp_path):
    config = load_config(CI_CONFIG)  # experts.seeds 0, 1: seed s imitates replicate s % 2
    files = []
    for method, seed in (("magail_optimal", 1), ("bc", 2), ("ippo", 1), ("expert", 1)):
        files.append(tmp_path / f"{method}{seed}.csv")
        pd.DataFrame([{"method": method, "seed": seed, "task": "original"}]).to_csv(files[-1])
    frame = write_evaluation_summary(config, files, tmp_path / "summary.csv")
    assert frame.expert.tolist()[:2] == [1, 0] and frame.expert.tolist()[3] == 1
    assert pd.isna(frame.expert[2])  # IPPO learns from no expert
    assert pd.read_csv(tmp_path / "summary.csv").expert.tolist()[:2] == [1, 0]
