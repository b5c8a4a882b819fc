"""Robustness sweeps: many policies in one batch, the tables, the figure, the pipeline's outputs."""

import subprocess

import numpy as np
import pandas as pd
import pytest
import torch
from test_workflow import job_outputs

from auvpaper.config import load_config
from auvpaper.eval import robustness as rb
from auvpaper.plots.robustness import plot_robustness
from auvpaper.rl.policy import build_policy
from conftest import CI_CONFIG, SNAKEMAKE


@pytest.fixture(scope="module")
def policies():
    cfg = load_config()
    return cfg, [build_policy(cfg, generator=torch.Generator().manual_seed(k)) for k in range(3)]


def test_a_run_scores_the_same_among_others_as_alone_when_greedy(policies):
    """All policies act through one stacked network on the same episodes: greedy, a run's
    metrics do not depend on the others in the batch."""
    cfg, models = policies
    runs = {("a", 1): models[0], ("b", 2): models[1], ("c", 3): models[2]}
    together = pd.DataFrame(rb.evaluate_world(cfg, runs, ["dense_closure"], 3, 7, True))
    alone = pd.DataFrame(rb.evaluate_world(cfg, {("b", 2): models[1]}, ["dense_closure"], 3, 7,
                                           True))
    pd.testing.assert_frame_equal(together[together.method == "b"].reset_index(drop=True), alone)
    assert list(together.method) == ["a", "b", "c"] and (together.episodes == 3).all()


def _world_rows(world, values, methods=("a", "b"), seeds=(1, 2, 3), tasks=("t1", "t2")):
    """Synthetic ``run_world`` rows: method b's success falls with the value, a's does not."""
    rows = []
    for v in values:
        for m in methods:
            for s in seeds:
                for t in tasks:
                    drop = 0.0 if m == "a" or v is None else v
                    rows.append({"world": world, "value": v, "method": m, "seed": s, "task": t,
                                 "episodes": 4, "greedy": False,
                                 "success_rate": max(0.0, 0.9 - drop - 0.01 * s),
                                 "mean_tracking_error": 0.1 + (drop or 0.0),
                                 "mean_route_distance_leader": 2.0 + s})
    return pd.DataFrame(rows)


def test_sweep_tables_and_summary(tmp_path):
    base = load_config().merged["methods"]  # the rows' methods: a a MAGAIL, b an IPPO
    cfg = load_config(overrides={"evaluation": {"tasks": ["original", "continuous"]},
                                 "methods": {"a": base["magail_optimal"], "b": base["ippo"]}})
    nominal = _world_rows("nominal", [None], tasks=("original", "continuous"))
    packet = _world_rows("packet_loss", [0.1, 0.25, 0.5], tasks=("original", "continuous"))
    table = rb.sweep_table(cfg, "packet_loss", nominal, packet)
    assert set(table.task) == {"original", "continuous", rb.ALL_TASKS}
    assert len(table) == 2 * 3 * 4  # methods x (tasks + all) x values (nominal included)
    nom = table[table.nominal]
    assert set(nom.value) == {0.0} and not nom.extrapolation.any()
    assert table[~table.nominal].extrapolation.all()  # training saw no packet loss
    b = table[(table.method == "b") & (table.task == rb.ALL_TASKS)].set_index("value")
    assert b.success_rate.to_dict() == pytest.approx({0.0: 0.88, 0.1: 0.78, 0.25: 0.63,
                                                      0.5: 0.38})
    assert (b.success_rate_low <= b.success_rate).all() and b.success_rate_low.notna().all()
    assert "turning_radius_m" not in table  # not a vehicle sweep
    s = rb.summary({"packet_loss": table}).set_index(["method", "metric"])
    assert s.loc[("b", "success_rate"), "worst"] == pytest.approx(0.38)
    assert s.loc[("b", "success_rate"), "worst_value"] == 0.5
    assert s.loc[("b", "mean_tracking_error"), "worst_value"] == 0.5  # worst = largest error
    assert s.loc[("a", "success_rate"), "nominal"] == pytest.approx(0.88)
    assert s.loc[("b", "success_rate"), "mean"] == pytest.approx(np.mean([.88, .78, .63, .38]))
    rudder = rb.sweep_table(cfg, "rudder_effectiveness", nominal,
                            _world_rows("rudder_effectiveness", [0.2, 0.6, 1.4, 3.0],
                                        tasks=("original", "continuous")))
    radius = rudder.drop_duplicates("value").set_index("value").turning_radius_m
    assert radius.is_monotonic_decreasing and 5 < radius[1.0] < 9  # SPEC §3: 5-9 m at 0.364
    worlds = {name: _world_rows(name, rb.world_values(cfg, name), tasks=("original", "continuous"))
              for name in cfg.robustness.sweeps} | {"nominal": nominal}
    roles = load_config(overrides={"evaluation": {"tasks": ["original", "continuous"]},
                                   "methods": {"a": base["magail_optimal"], "b": base["ippo"]},
                                   "roles": {"imitation_optimal": "a", "baseline": "b",
                                             "strong_baseline": None}})
    d = rb.degradation(roles, worlds).set_index("sweep")
    assert len(d) == len(cfg.robustness.sweeps) and d.loc["packet_loss", "verdict"] == (
        "a degrades less")
    assert d.loc["packet_loss", "difference_b_minus_a"] == pytest.approx(np.mean([.1, .25, .5]))
    path = tmp_path / "robustness.png"
    plot_robustness({"packet_loss": table, "rudder_effectiveness": rudder},
                    {"packet_loss": "p", "rudder_effectiveness": "x"}, path)
    assert path.stat().st_size > 20_000


def test_the_pipeline_writes_every_sweep(ci_run):
    cfg = load_config(CI_CONFIG)
    root = ci_run / "results/robustness"
    assert (ci_run / "figures/robustness.png").stat().st_size > 50_000
    methods, seeds, tasks = len(cfg.methods), len(cfg.runs.seeds), len(cfg.evaluation.tasks)
    for name, sweep in cfg.robustness.sweeps.items():
        table = pd.read_csv(root / f"{name}.csv")
        assert len(table) == methods * (tasks + 1) * len(sweep.values), name
        assert table.value.drop_duplicates().tolist() == list(sweep.values)
        assert (table.seeds == seeds).all() and table.success_rate.between(0, 1).all()
        world = pd.read_csv(root / "worlds" / f"{name}.csv")
        assert (world.episodes == cfg.robustness.episodes).all()
        assert (ci_run / f"benchmarks/robustness_world/{name}.tsv").exists()
    summary = pd.read_csv(root / "summary.csv")
    assert len(summary) == methods * len(cfg.robustness.sweeps) * len(rb.METRICS)
    assert not list(root.rglob("*.h5"))  # numbers only, no traces


def test_editing_one_sweep_reruns_its_world_only(ci_run, tmp_path):
    override = tmp_path / "sweep.yaml"
    override.write_text("robustness: {sweeps: {packet_loss: {key: world.packet_loss, "
                        "values: [0.0, 0.3]}}}\n")
    proc = subprocess.run([*SNAKEMAKE, "-n", "--cores", "1", "--configfile",
                           "tests/config-ci.yaml", str(override)], cwd=ci_run,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert job_outputs(proc.stdout)["robustness_world"] == {
        "results/robustness/worlds/packet_loss.csv"}
