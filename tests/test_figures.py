"""Figure and table functions on small synthetic inputs."""

import numpy as np
import pandas as pd

from auvpaper.plots.learning_curves import plot_learning_curves, smoothed
from auvpaper.plots.tables import PAPER_TABLE3, table3, write_table3


def fake_curve(method, seed, n=120, level=100.0):
    rng = np.random.default_rng(seed)
    return pd.DataFrame({"run": method, "seed": seed, "episode": np.arange(1, n + 1),
                         "env_steps": np.arange(1, n + 1) * 200, "wall_s": np.arange(n) * 0.1,
                         "return_leader": level + rng.normal(0, 5, n),
                         "return_follower": level - 20 + rng.normal(0, 5, n),
                         "length": 200, "success": True})


SELECTION = pd.DataFrame({"selection": ["optimal", "optimal", "suboptimal", "suboptimal"],
                          "agent": ["leader", "follower"] * 2,
                          "mean_return": [198.0, 178.0, 180.0, 150.0]})


def test_smoothed_is_a_trailing_mean():
    c = fake_curve("ippo", 1, n=20)
    s = smoothed({("ippo", 1): c}, window=5, every=1)
    lead = s[s.agent == "leader"]["return"].to_numpy()
    np.testing.assert_allclose(lead[4], c.return_leader[:5].mean())


def test_learning_curve_figure(tmp_path):
    curves = {(m, s): fake_curve(m, s) for m in ("magail_optimal", "ippo", "bc")
              for s in (1, 2)}
    for name in ("f.png", "f.pdf"):
        plot_learning_curves(curves, SELECTION, ["magail_optimal", "ippo"], tmp_path / name,
                             window=10, lines={"bc": curves[("bc", 1)]})
        assert (tmp_path / name).stat().st_size > 10_000


def test_table3(tmp_path):
    rows = []
    for method, rate in (("magail_optimal", 0.9), ("ippo", 0.5), ("bc", 1.0)):
        for seed in (1, 2):
            for task in ("original", "dense_closure"):
                rows.append({"method": method, "seed": seed, "task": task, "episodes": 100,
                             "success_rate": rate + 0.05 * seed, "greedy": False})
    t = table3(pd.DataFrame(rows), ["original", "dense_closure"])
    assert len(t) == 4 and set(t.algorithm) == {"MAGAIL", "IPPO"}
    r = t[(t.task == "dense_closure") & (t.algorithm == "IPPO")].iloc[0]
    assert r.success_rate == 0.575 and r.episodes == 200
    assert r.paper_success_rate == PAPER_TABLE3[("dense_closure", "IPPO")] == 0.43
    write_table3(t, tmp_path / "t.csv", tmp_path / "t.md")
    md = (tmp_path / "t.md").read_text()
    assert "| dense_closure | IPPO | 57.5 % | 55-60 % | 200 | 43 % |" in md


def test_episode_figures(tmp_path):
    import torch

    from auvpaper.config import load_config
    from auvpaper.data import write_demos
    from auvpaper.plots.episodes import episode_trace, plot_time_series, plot_trajectories
    from auvpaper.rl.networks import ActorCritic
    from auvpaper.rl.rollout import rollout

    config = load_config()
    torch.manual_seed(0)
    model = ActorCritic.from_config(config, 8, (5, 10))
    eps = rollout(config, model, 2, 5, False, task="dense_closure", record=True)
    path = tmp_path / "t.h5"
    write_demos(path, eps, config, seed=5)
    tr = episode_trace(path)
    assert tr["leader"]["obs"].shape[1] == 8
    np.testing.assert_array_equal(tr["follower"]["position"], eps[0].trace["position"][1])
    plot_time_series({"magail_optimal": tr, "ippo": tr}, 0.4, tmp_path / "ts.png", "Dense")
    plot_trajectories(config, [("dense_closure", {"magail_optimal": tr})], tmp_path / "xy.pdf")
    assert (tmp_path / "ts.png").stat().st_size > 10_000
    assert (tmp_path / "xy.pdf").stat().st_size > 5_000


def test_benchmark_tables(tmp_path):
    from auvpaper.bench import benchmark_tables

    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    for name, s in (("train_run/ippo_seed1", 10.0), ("train_run/ippo_seed2", 14.0),
                    ("calibration", 2.0)):
        p = tmp_path / "benchmarks" / f"{name}.tsv"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(header + f"{s}\t0:00:{int(s):02d}\t100\t0\t0\t0\t0\t0\t90\t{s}\n")
    jobs, rules = benchmark_tables(tmp_path / "benchmarks", tmp_path / "j.csv", tmp_path / "r.csv")
    assert jobs.job.tolist()[0] == "train_run/ippo_seed2"
    r = rules.set_index("rule")
    assert r.loc["train_run", "jobs"] == 2 and r.loc["train_run", "total_wall_s"] == 24.0
    assert r.loc["calibration", "peak_rss_mb"] == 100
