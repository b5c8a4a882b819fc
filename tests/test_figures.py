"""Figure and table functions on small synthetic inputs."""

import numpy as np
import pandas as pd
import pytest
import scipy.stats
import synthetic as syn

from auvpaper.config import AGENTS, load_config
from auvpaper.eval.stats import Bootstrap, wilson
from auvpaper.eval.summary import final_count, final_mean, write_summary, write_training_summary
from auvpaper.pipeline.study import run_dir
from auvpaper.plots.learning_curves import plot_learning_curves, smoothed
from auvpaper.plots.markdown import PAPER_TABLE3, table3, write_table3
from auvpaper.plots.scores import plot_scores
from auvpaper.plots.style import METHOD_STYLES, method_colour, method_label
from conftest import CI_CONFIG

FAST = Bootstrap(resamples=500)


@pytest.fixture(scope="module")
def study_files(tmp_path_factory):
    """Synthetic curves, selections and summaries: 10 seeds x 3 expert replicates."""
    return syn.write_files(tmp_path_factory.mktemp("study"))


def fake_curve(method, seed, n=120, level=100.0):
    rng = np.random.default_rng(seed)
    return pd.DataFrame({"run": method, "seed": seed, "episode": np.arange(1, n + 1),
                         "env_steps": np.arange(1, n + 1) * 200, "wall_s": np.arange(n) * 0.1,
                         "return_leader": level + rng.normal(0, 5, n),
                         "return_follower": level - 20 + rng.normal(0, 5, n),
                         "length": 200, "success": True})


def test_smoothed_is_a_trailing_mean():
    c = fake_curve("ippo", 1, n=20)
    s = smoothed({("ippo", 1): c}, window=5, every=1, agents=AGENTS)
    lead = s[s.agent == "leader"]["return"].to_numpy()
    np.testing.assert_allclose(lead[4], c.return_leader[:5].mean())


def test_final_is_the_last_tenth_of_training():
    assert final_count(3000) == 300 and final_count(5) == 1 and final_count(11) == 2
    assert final_mean(np.r_[np.zeros(90), np.ones(10)]) == 1.0
    with pytest.raises(ValueError, match="without episodes"):
        final_mean([])


def test_training_summary_normalises_by_the_runs_own_expert(tmp_path):
    curves, selections = {}, {}
    for k in (0, 1):
        sel = syn.selection(0)
        sel["mean_return"] = [200.0, 100.0, 150.0, 80.0] if k == 0 else [100.0, 50.0, 90, 40]
        selections[k] = tmp_path / f"sel{k}.csv"
        sel.to_csv(selections[k], index=False)
    for m in ("magail_optimal", "ippo"):
        for seed in (1, 2):
            c = fake_curve(m, seed, n=100)
            c["return_leader"] = np.r_[np.zeros(90), np.full(10, 90.0)]
            curves[m, seed] = tmp_path / f"{m}{seed}.csv"
            c.to_csv(curves[m, seed], index=False)
    experts = {(m, s): (s % 2 if m != "ippo" else None) for m, s in curves}
    normalisers = {(m, s): s % 2 for m, s in curves}  # IPPO too: the replicate of its unit
    t = write_summary(curves, selections, experts, tmp_path / "training.csv", AGENTS,
                      normalisers)
    lead = t[t.agent == "leader"].set_index(["method", "seed"])
    assert lead.loc[("magail_optimal", 2), "expert"] == 0
    assert lead.loc[("magail_optimal", 2), "normalised_final"] == pytest.approx(90 / 200)
    assert lead.loc[("magail_optimal", 1), "normalised_final"] == pytest.approx(90 / 100)
    assert lead.loc[("magail_optimal", 1), "auc_normalised"] == pytest.approx(9 / 100)
    assert pd.isna(lead.loc[("ippo", 1), "expert"])  # IPPO learns from no expert ...
    assert lead.loc[("ippo", 1), "normaliser"] == 1  # ... and is normalised by its unit's
    assert lead.loc[("ippo", 1), "expert_return"] == 100.0
    assert lead.loc[("ippo", 2), "normalised_final"] == pytest.approx(90 / 200)
    assert pd.isna(lead.loc[("magail_optimal", 1), "episodes_to_90pct"])  # trailing mean: 9
    back = pd.read_csv(tmp_path / "training.csv")
    assert back.expert.dropna().tolist() == [1, 1, 0, 0]
    with pytest.raises(ValueError, match="replicate 5, which has no selection.csv"):
        write_summary(curves, selections, {**experts, ("ippo", 1): 5}, tmp_path / "x.csv",
                      AGENTS, normalisers)
    with pytest.raises(ValueError, match="is normalised by expert replicate 7"):
        write_summary(curves, selections, experts, tmp_path / "x.csv", AGENTS,
                      {**normalisers, ("ippo", 2): 7})

    # the rule's way: each curve in its run folder (a variant's prefix allowed), each run's
    # replicate from the config (the CI config: experts.seeds 0, 1, so seed s imitates s % 2)
    config = load_config(CI_CONFIG)
    files = []
    for (m, s), path in curves.items():
        files.append(tmp_path / "results/variants/v" / run_dir(m, s) / "curve.csv")
        files[-1].parent.mkdir(parents=True)
        files[-1].write_bytes(path.read_bytes())
    ruled = write_training_summary(config, files[::-1], [selections[0], selections[1]],
                                   tmp_path / "ruled.csv")
    pd.testing.assert_frame_equal(ruled, t)


def test_one_label_and_colour_per_method():
    labels = [v[0] for v in METHOD_STYLES.values()]
    colours = [v[1] for v in METHOD_STYLES.values()]
    assert len(set(labels)) == len(labels) and len(set(colours)) == len(colours)
    assert method_label("my_method") == "my_method"
    assert method_colour("my_method") == method_colour("my_method")


def test_learning_curve_figures(study_files, tmp_path):
    curves = {k: pd.read_csv(p) for k, p in study_files["curves"].items()}
    selections = {k: pd.read_csv(p) for k, p in study_files["selections"].items()}
    for name in ("f.png", "f.pdf"):
        plot_learning_curves(curves, selections, syn.ROLES.paper_methods(), tmp_path / name,
                             settings=FAST, agents=AGENTS)
        assert (tmp_path / name).stat().st_size > 10_000
    plot_learning_curves(curves, selections, syn.ROLES.extra_methods(), tmp_path / "x.png",
                         finals=["bc"], per_seed=True, settings=FAST, agents=AGENTS)
    assert (tmp_path / "x.png").stat().st_size > 10_000


def test_scores_figure(study_files, tmp_path):
    training = pd.read_csv(study_files["training"])
    plot_scores(training, syn.ROLES, list(syn.METHODS), tmp_path / "s.png", FAST)
    assert (tmp_path / "s.png").stat().st_size > 10_000


def test_table3(tmp_path):
    rows = []
    for method, rate in (("magail_optimal", 0.9), ("ippo", 0.5), ("bc", 1.0)):
        for seed in (1, 2):
            for task in ("original", "dense_closure"):
                rows.append({"method": method, "seed": seed, "task": task, "episodes": 100,
                             "success_rate": rate + 0.05 * seed, "greedy": False})
    t = table3(pd.DataFrame(rows), ["original", "dense_closure"], syn.ROLES, FAST)
    assert len(t) == 4 and set(t.algorithm) == {"MAGAIL", "IPPO"}
    r = t[(t.task == "dense_closure") & (t.algorithm == "IPPO")].iloc[0]
    assert r.success_rate == pytest.approx(0.575) and r.episodes == 200
    # two seeds (0.55, 0.6): Wilson at the effective size p(1 - p) / var x (z / t_1)^2
    var = np.var([0.55, 0.6], ddof=1) / 2
    z, t1 = scipy.stats.norm.ppf(0.975), scipy.stats.t.ppf(0.975, 1)
    low, high = wilson(0.575, 0.575 * 0.425 / var * (z / t1) ** 2, z)
    assert r.success_rate_low == pytest.approx(low) and r.success_rate_high == pytest.approx(high)
    assert r.paper_success_rate == PAPER_TABLE3[("dense_closure", "IPPO")] == 0.43
    write_table3(t, tmp_path / "t.csv", tmp_path / "t.md")
    md = (tmp_path / "t.md").read_text()
    assert (f"| dense_closure | IPPO | 57.5 % | {100 * low:.1f}-{100 * high:.1f} % | 55-60 % | "
            "200 | 43 % |") in md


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
    assert r.loc["train_run", "total_cpu_s"] == 24.0  # the files' cpu_time column
    assert r.loc["calibration", "peak_rss_mb"] == 100


def test_fig14_has_the_c10_slope_panel_with_the_claims_numbers(tmp_path, monkeypatch):
    import auvpaper.plots.delay as delay_plot
    from auvpaper.eval.claims import delay_slopes
    from auvpaper.eval.stats import estimate

    # seed s: mean e_t = 0.05 + 0.01 s x delay, so its slope is 0.01 s per second of delay
    rows, steps, example = [], [], []
    for delay in (0.0, 0.2, 0.6, 1.0):
        for seed in range(1, 6):
            for episode in range(3):
                rows.append({"delay_s": delay, "seed": seed, "episode": episode,
                             "success": True, "length": 100, "greedy": False,
                             "mean_tracking_error": 0.05 + 0.01 * seed * delay,
                             "return_follower": 150.0})
        for k in range(20):
            steps.append({"delay_s": delay, "step": k, "time_s": 0.5 * k, "mean": 0.1,
                          "q25": 0.05, "q75": 0.15, "episodes": 15})
            example.append({"delay_s": delay, "step": k, "time_s": 0.5 * k,
                            "tracking_error": 0.1 + delay})
    episodes = pd.DataFrame(rows)
    np.testing.assert_allclose(delay_slopes(episodes).value, 0.01 * np.arange(1, 6))
    drawn = []
    original = delay_plot.save_figure
    monkeypatch.setattr(delay_plot, "save_figure",
                        lambda fig, path: (drawn.append(fig), original(fig, path))[1])
    delay_plot.plot_delay(pd.DataFrame(example), pd.DataFrame(steps), episodes,
                          tmp_path / "fig14.png", "magail_optimal", FAST, "iqm")
    assert (tmp_path / "fig14.png").stat().st_size > 10_000
    (fig,) = drawn
    titles = [ax.get_title() for ax in fig.axes]
    assert [t[:3] for t in titles] == ["(a)", "(b)", "(c)"] and "C10" in titles[2]
    ax = fig.axes[2]
    assert "1/s" in ax.get_ylabel() and "Eq. 22" in fig.axes[0].get_ylabel()
    points = [line for line in ax.lines if line.get_label() == "one seed"]
    np.testing.assert_allclose(points[0].get_ydata(), 0.01 * np.arange(1, 6))
    e = estimate(0.01 * np.arange(1, 6), FAST, "iqm")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert f"IQM {e.iqm:.2g} 1/s" in labels and f"mean {e.mean:.2g} 1/s" in labels
    assert f"95 % CI of the IQM: [{e.low:.2g}, {e.high:.2g}] 1/s" in labels
    band = ax.patches[0]  # the CI, from the same bootstrap as the claims'
    assert band.get_y() == pytest.approx(e.low)
    assert band.get_y() + band.get_height() == pytest.approx(e.high)
    # the legend sits below the panel: it covers no point
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()  # the saved figure was closed
    legend = ax.get_legend().get_window_extent(renderer)
    assert legend.y1 < ax.get_window_extent(renderer).y0
