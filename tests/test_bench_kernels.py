"""`auvpaper bench kernels`: the product counts behind each kernel's rate, and the command."""

import json

import numpy as np
import pytest

from auvpaper import bench_kernels
from auvpaper.cli import main
from auvpaper.rl import kernels
from conftest import CI_CONFIG


def _layers(*sizes, nets=3):
    return tuple(np.zeros((nets, i, o), np.float32)
                 for i, o in zip(sizes[:-1], sizes[1:], strict=True))


def test_mlp_products_are_the_forward_and_the_backward_of_each_layer():
    ws = _layers(18, 128, 128, 1)
    assert bench_kernels.mlp_products(ws, 512, backward=False) == [
        (512, 18, 128), (512, 128, 128), (512, 128, 1)]
    # weight gradients h.T @ g for every layer; input gradients g @ W.T above the first only
    assert bench_kernels.mlp_products(ws, 512, backward=True) == [
        (512, 18, 128), (512, 128, 128), (512, 128, 1),
        (18, 512, 128), (128, 512, 128), (128, 512, 1),
        (512, 128, 128), (512, 1, 128)]


def test_call_products_count_every_step_of_every_row():
    """ppo_update: an actor and its critic per step; discriminator_update: one network per
    step on expert and policy halves; the forwards: one pass per stacked row."""
    ws = _layers(8, 64, 64, 10, nets=8)
    adam = kernels.AdamState(ws, (), (), (), (), (), np.zeros(4), np.zeros(4),
                             np.array([9, 9, 0, 3]), 0.9, 0.999, 1e-5)
    params = kernels.PPOParams(128, 0.2, 0.5, 0.0, 0.5, True, 0, 8)
    ppo = bench_kernels.call_products("ppo_update", (adam, None, params, None))
    assert ppo[(128, 8, 64)] == 2 * 21 and ppo[(8, 128, 64)] == 2 * 21
    assert (128, 64, 8) not in ppo  # no input gradient of the first layer
    data = kernels.DiscriminatorData(None, None, None, np.zeros((4, 21, 256, 18)), None)
    disc = bench_kernels.call_products("discriminator_update", (adam, data, 10, 0, None))
    assert disc[(512, 64, 64)] == 21 + 21  # the forward's and an input gradient's shape
    obs = np.zeros((5, 16, 8), np.float32)
    sample = bench_kernels.call_products("sample_actions", (ws, (), obs))
    assert sample == {(16, 8, 64): 5, (16, 64, 64): 5, (16, 64, 10): 5}
    critic = bench_kernels.call_products("critic_values", (ws, (), 5, obs))
    assert critic == sample
    with pytest.raises(ValueError, match="nonsense"):
        bench_kernels.call_products("nonsense", ())


def test_timed_kernels_records_calls_and_puts_the_kernels_back():
    from auvpaper.env.batch import FormationBatch

    step = FormationBatch.step
    original = kernels.sample_actions
    with bench_kernels.timed_kernels() as record:
        assert kernels.sample_actions is not original
        ws = _layers(8, 16, 4, nets=2)
        bs = tuple(np.zeros((2, 1, w.shape[2]), np.float32) for w in ws)
        obs = np.ones((2, 3, 8), np.float32)
        actions, logp = np.zeros((2, 3), np.int64), np.zeros((2, 3), np.float32)
        kernels.sample_actions(ws, bs, obs, np.full((2, 3), 0.5), np.zeros((2, 4), np.float32),
                               np.array([3, 3]), 0, actions, logp)
    assert kernels.sample_actions is original and FormationBatch.step is step
    assert record["sample_actions"]["calls"] == 1
    assert record["sample_actions"]["products"] == {(3, 8, 16): 2, (3, 16, 4): 2}


def test_kernel_report_ratio_is_time_at_the_best_rate_over_time_taken(monkeypatch):
    monkeypatch.setattr(bench_kernels, "best_product_rate",
                        lambda m, k, n, timings: {"gflop_per_s": 10.0, "by": "numpy"})
    record = {"ppo_update": {"seconds": 2.0, "calls": 1,
                             "products": {(100, 100, 100): 10_000}},  # 20 GFLOP
              "environment": {"seconds": 1.0, "calls": 5, "products": {}}}
    rows = {r["name"]: r for r in bench_kernels.kernel_report(record, total_seconds=4.0)}
    assert rows["ppo_update"]["gflop_per_s"] == pytest.approx(10.0)
    assert rows["ppo_update"]["ratio"] == pytest.approx(1.0)  # 2 s at 10 GFLOP/s in 2 s
    assert rows["ppo_update"]["share"] == pytest.approx(0.5)
    assert rows["environment"]["ratio"] is None and rows["environment"]["share"] == 0.25


def test_bench_kernels_json_lists_every_kernel_with_its_ratio(capsys):
    capsys.readouterr()
    assert main(["bench", "kernels", "--seeds", "1", "--episodes", "3", "--timings", "1",
                 "--config", str(CI_CONFIG), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    names = {r["name"] for r in rows}
    assert set(bench_kernels.KERNELS) <= names and bench_kernels.ENVIRONMENT in names
    for r in rows:
        if r["name"] in bench_kernels.KERNELS:
            assert 0 < r["ratio"] and r["best_gflop_per_s"] > 0 and r["calls"] > 0


def test_the_ppo_step_is_parted_at_the_shapes_of_its_last_call(capsys):
    """--full: the PPO minibatch step's parts, each timed alone, and the rest, adding up to the
    step, beside the step's products at the best rates."""
    capsys.readouterr()
    assert main(["bench", "kernels", "--seeds", "1", "--episodes", "3", "--timings", "1",
                 "--config", str(CI_CONFIG), "--json", "--full"]) == 0
    parts = json.loads(capsys.readouterr().out)["ppo_update_parts"]
    by = {p["name"]: p for p in parts["parts"]}
    assert list(by) == [*bench_kernels.PPO_PARTS, "rest"]
    assert all(by[n]["us"] > 0 for n in bench_kernels.PPO_PARTS)
    assert sum(p["us"] for p in parts["parts"]) == pytest.approx(parts["step_us"])
    assert sum(p["share"] for p in parts["parts"]) == pytest.approx(1.0)
    assert parts["products_at_best_us"] > 0  # (at CI's tiny shapes Python's call overhead
    # slows the timed products alone more than the kernels', so no order is asserted)
    assert "ppo_update per minibatch step" in bench_kernels.ppo_parts_line(parts)


def test_bench_kernels_names_a_method_without_a_discriminator():
    with pytest.raises(SystemExit, match="'ippo' is not a magail method"):
        main(["bench", "kernels", "--method", "ippo", "--config", str(CI_CONFIG)])
