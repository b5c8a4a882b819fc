"""The auvpaper command line."""

import json
import subprocess
import sys

import pytest

from auvpaper.cli import main
from conftest import CI_CONFIG


def run(*args):
    """``python -m auvpaper.cli ARGS`` in a process of its own: the entry point itself."""
    proc = subprocess.run([sys.executable, "-m", "auvpaper.cli", *args], capture_output=True,
                          text=True, timeout=600)
    return proc


def run_json(capsys, *args) -> dict:
    """``main(ARGS)`` in this process (no second start-up of torch and the kernels) and its
    JSON output."""
    capsys.readouterr()
    code = main(list(args))
    out = capsys.readouterr()
    assert code in (0, None), out.err
    return json.loads(out.out)


def test_calibrate_json(capsys):
    data = run_json(capsys, "calibrate", "--config", str(CI_CONFIG), "--json")
    assert set(data) == {"speed", "turn"}
    assert set(data["speed"]) == {"-250", "-300", "-350"}
    assert 1.4 < data["speed"]["-300"] < 1.6
    assert len(data["turn"]) == 12
    assert {"rudder", "rotor", "radius_m", "speed"} <= set(data["turn"][0])


def test_bench_env_json(capsys):
    data = run_json(capsys, "bench", "env", "--num-envs", "8", "--steps", "5", "--json")
    assert data["num_envs"] == 8 and data["agent_steps_per_s"] > 0


def test_bench_env_times_each_column_length_in_agent_steps(capsys):
    data = run_json(capsys, "bench", "env", "--num-envs", "4", "--steps", "5", "--followers", "1",
                    "3", "--json")
    assert [(r["followers"], r["agents"]) for r in data] == [(1, 2), (3, 4)]
    for r in data:
        assert r["agent_steps_per_s"] == pytest.approx(r["agents"] * r["env_steps_per_s"])
        assert r["us_per_agent_step"] == pytest.approx(1e6 / r["agent_steps_per_s"])


def test_bench_env_repeats_interleave_the_cases_and_keep_the_median(capsys, monkeypatch):
    """`--repeats 3`: every case once, then again (so a slow spell of the machine falls on
    every case alike), each case's median pass reported with all its passes; the ratio is of
    the medians; `--repeats 0` is an error naming the option."""
    import auvpaper.bench as bench

    calls, seconds = [], iter([3.0, 8.0, 1.0, 6.0, 2.0, 4.0])  # planar, six_dof, planar, ...

    def fake(config, num_envs, steps, task="original", seed=0):
        calls.append(config.vehicle.model)
        s = next(seconds)
        return {"num_envs": num_envs, "steps": steps, "task": task, "model": config.vehicle.model,
                "followers": 1, "agents": 2, "agent_steps": 100, "episodes_finished": 0,
                "seconds": s, "agent_steps_per_s": 100 / s, "env_steps_per_s": 50 / s,
                "us_per_agent_step": 1e4 * s, "threads": 1}

    monkeypatch.setattr(bench, "bench_env", fake)
    data = run_json(capsys, "bench", "env", "--models", "planar", "six_dof", "--num-envs", "2",
                    "--steps", "3", "--repeats", "3", "--json")
    assert calls == ["planar", "six_dof"] * 3
    assert [r["pass_seconds"] for r in data] == [[3.0, 1.0, 2.0], [8.0, 6.0, 4.0]]
    assert [r["seconds"] for r in data] == [2.0, 6.0] and data[0]["repeats"] == 3
    assert data[1]["ratio_to_first_model"] == pytest.approx(2.0 / 6.0)
    proc = run("bench", "env", "--repeats", "0")
    assert proc.returncode != 0 and "--repeats" in proc.stderr and "Traceback" not in proc.stderr


def test_bench_env_torchrl_json(capsys):
    """The raw batch, the TorchRL env and the PettingZooWrapper path side by side (optional)."""
    pytest.importorskip("torchrl", reason="optional: pip install -e '.[benchmarl]'")
    data = run_json(capsys, "bench", "env", "--torchrl", "--num-envs", "4", "--steps", "5",
                    "--json")
    assert [r["num_envs"] for r in data["sizes"]] == [4]
    assert data["sizes"][0]["raw_env_steps_per_s"] > 0
    assert data["sizes"][0]["torchrl_env_steps_per_s"] > 0
    assert data["pettingzoo_wrapper_minimal_infos_env_steps_per_s"] > 0


def test_late_returns_average_the_episodes_of_the_last_window():
    import pandas as pd

    from auvpaper.bench import late_returns

    curve = pd.DataFrame({"env_steps": [100, 5000, 6500, 9000, 12000],
                          "return_leader": [1.0, 2.0, 3.0, 4.0, 5.0],
                          "return_follower": [-1.0, -2.0, -3.0, -4.0, -8.0]})
    assert late_returns(curve, ("leader", "follower"), window=6000) == {"leader": 4.0,
                                                                        "follower": -5.0}


def test_bad_config_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle: {mass: -1}\n")
    assert main(["calibrate", "--config", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "vehicle.mass" in err and "-1" in err and "Traceback" not in err


@pytest.mark.parametrize("argv", [["bench"], ["nonsense"]])
def test_usage_errors(argv):
    with pytest.raises(SystemExit):
        main(argv)


@pytest.mark.parametrize("method", ["ippo", "magail_optimal"])
def test_bench_train_json_is_an_aggregate_over_the_group(method, capsys):
    data = run_json(capsys, "bench", "train", "--seeds", "2", "--method", method, "--episodes",
                    "4", "--config", str(CI_CONFIG), "--json")
    assert data["seeds"] == 2 and data["method"] == method and data["episodes_per_run"] == 4
    assert data["episodes_per_s"] == pytest.approx(8 / data["seconds"])
    assert 0 < data["ppo_update_share"] < 1 and data["ppo_update_gflop_per_s"] > 0
    if method == "ippo":  # no discriminator
        assert data["matmul"] is None and data["discriminator_share"] == 0
    else:
        assert data["matmul"] == "fp32" and 0 < data["discriminator_share"] < 1


def test_bench_train_times_each_matmul_in_turn(capsys):
    """`--matmul fp32 bf16`: one row per (K, precision), the precision that ran named (bf16
    only where the CPU has bf16 hardware)."""
    from auvpaper.rl.precision import bf16_features

    data = run_json(capsys, "bench", "train", "--seeds", "1", "--method", "magail_optimal",
                    "--episodes", "2", "--config", str(CI_CONFIG), "--matmul", "fp32", "bf16",
                    "--json")
    assert [r["matmul"] for r in data] == ["fp32", "bf16" if bf16_features() else "fp32"]


def test_bench_train_repeat_reports_the_fastest_timing(capsys, monkeypatch):
    """`--repeat 3`: the same runs timed three times, the fastest reported; `--repeat 0` is an
    error naming the option."""
    import auvpaper.bench as bench

    calls = []
    real = bench.bench_train

    def counted(*args, **kwargs):
        out = real(*args, **kwargs)
        calls.append(out["seconds"])
        return out

    monkeypatch.setattr(bench, "bench_train", counted)
    data = run_json(capsys, "bench", "train", "--seeds", "1", "--episodes", "2", "--config",
                    str(CI_CONFIG), "--repeat", "3", "--json")
    timings = calls[:-1]  # the three timings, then the call that chose among them
    assert len(timings) == 3 and data["repeats"] == 3 and data["seconds"] == min(timings)
    proc = run("bench", "train", "--episodes", "2", "--repeat", "0")
    assert proc.returncode != 0 and "--repeat" in proc.stderr and "0" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_digest_is_the_same_twice_and_moves_with_the_world(capsys):
    """`auvpaper digest`: one digest per model, the same on a second run, another under another
    delay; a bad option is an error naming it."""
    args = ["digest", "--models", "planar", "--envs", "2", "--steps", "8", "--config",
            str(CI_CONFIG), "--json"]
    first, again = run_json(capsys, *args), run_json(capsys, *args)
    assert [r["model"] for r in first] == ["planar"] and first[0]["task"] == "dense_closure"
    assert len(first[0]["digest"]) == 32 and first == again
    assert run_json(capsys, *args, "--delay", "0")[0]["digest"] != first[0]["digest"]
    proc = run("digest", "--models", "planar", "--steps", "0")
    assert proc.returncode != 0 and "--steps" in proc.stderr and "Traceback" not in proc.stderr


def test_bench_train_refuses_behaviour_cloning():
    proc = run("bench", "train", "--method", "bc", "--episodes", "2")
    assert proc.returncode == 2 and "bc" in proc.stderr and "Traceback" not in proc.stderr


def test_bench_products_names_the_bf16_features_it_found(capsys, monkeypatch):
    """`bench products`: both precisions' rates of every product and the CPU's bf16 features
    (the products shrunk and timed once: a benchmark prints numbers, a test checks its form)."""
    import auvpaper.bench as bench
    from auvpaper.rl.precision import BF16_FEATURES

    monkeypatch.setattr(bench, "PRODUCT_SHAPES", ((16, 8, 4), (32, 16, 8)))
    data = run_json(capsys, "bench", "products", "--timings", "1", "--json")
    assert set(data["bf16_features"]) <= set(BF16_FEATURES)
    assert [(r["m"], r["k"], r["n"]) for r in data["products"]] == [(16, 8, 4), (32, 16, 8)]
    for r in data["products"]:
        assert r["fp32_gflop_per_s"] > 0 and r["bf16_gflop_per_s"] > 0
        assert r["bf16_over_fp32"] == pytest.approx(r["bf16_gflop_per_s"] / r["fp32_gflop_per_s"])


def test_coverage_defaults_to_the_config_design(capsys):
    assert main(["coverage", "--studies", "50", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert (r["experts"], r["runs"], r["studies"], r["episodes"]) == (10, 10, 50, 100)
    assert 0 <= r["coverage"] <= 1 and r["width"] > 0 and r["mc_error"] > 0
    assert main(["coverage", "--experts", "3", "--seeds-per-expert", "3", "--paired",
                 "--kind", "success", "--rate", "0.9", "--studies", "30"]) == 0
    text = capsys.readouterr().out
    assert "3 experts x 3 seeds" in text and "unpaired difference: coverage" in text
    assert main(["coverage", "--kind", "improvement", "--shift", "2", "--studies", "20",
                 "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["kind"] == "improvement" and 0.5 < r["truth"] < 1 and "unpaired_coverage" not in r


@pytest.mark.parametrize(("argv", "message"), [
    (["--experts", "0"], "--experts = 0 is out of range"),
    (["--kind", "success", "--rate", "1.2"], "--rate = 1.2 is out of range"),
    (["--studies", "-3"], "--studies = -3 is out of range"),
    (["--experts", "1", "--seeds-per-expert", "1"], "at least 2 runs"),
])
def test_coverage_names_a_bad_option(argv, message, capsys):
    assert main(["coverage", *argv]) == 2
    assert message in capsys.readouterr().err
