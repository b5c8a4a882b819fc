"""Trained formations (docs/formations.md): the CI config's tiny two-follower chain run as a
Snakemake module, its demonstrations of every agent, its evaluation and the comparison with the
zero-shot column; and the zero-shot columns of the default pipeline."""

import json
from pathlib import Path

import h5py
import pandas as pd
import pytest

from conftest import Processes, background, target_on_ci_copy


@background("formations_run")
def run_formations(folder: Path, procs: Processes, earlier: dict) -> Path:
    """`snakemake formations` in a copy of the finished CI run (its nominal study reused),
    beside the variants scenario (as measured: the two leave cores idle between their jobs)."""
    ci = earlier["ci_run"].result()
    return target_on_ci_copy("formations", folder, procs, ci)


@pytest.fixture(scope="session")
def formations_run(_background):
    return _background["formations_run"].result()


def test_a_trained_formation_demonstrates_every_agent(formations_run):
    study = formations_run / "results/formations/ci_column2/results"
    with h5py.File(study / "demos/e0/optimal.h5") as f:
        agents = [str(a) for a in f.attrs["agents"]]
        assert agents == ["leader", "follower_1", "follower_2"]
        assert json.loads(f["config"][()])["formation"]["followers"] == 2
        for agent in agents:
            assert f"episode_0/observations/{agent}" in f
    summary = pd.read_csv(study / "eval/summary.csv")
    assert {"return_follower_1", "return_follower_2",
            "mean_follower_2_distance_error"} <= set(summary.columns)
    assert (formations_run / "results/formations/ci_column2/figures/fig08.png").stat().st_size


def test_the_trained_formation_is_compared_with_the_zero_shot_column(formations_run):
    table = pd.read_csv(formations_run / "results/formations/comparison.csv")
    assert set(table.formation) == {"ci_column2"} and set(table.followers) == {2}
    assert set(table.position) == {"formation", "1", "2"}
    assert set(table.verdict) <= {"trained better", "zero-shot better", "inconclusive"}
    assert len(set(table.method)) == 7  # the six methods and the CI's plug-in
    text = (formations_run / "results/formations/comparison.md").read_text()
    assert "tracking error e_t, follower 2" in text and "ci_column2" in text


def test_the_default_pipeline_evaluates_zero_shot_columns(ci_run):
    table = pd.read_csv(ci_run / "results/columns/table.csv")
    assert sorted(set(table.followers)) == [1, 2, 3]
    longest = table[table.followers == 3]
    assert sorted(set(longest.position)) == [1, 2, 3]
    assert set(table.task) == {"original", "continuous", "dense_closure", "all"}
    slopes = pd.read_csv(ci_run / "results/columns/slopes.csv")
    assert sorted(set(slopes.followers)) == [2, 3]
    for name in ("columns.png", "columns_trajectories.png"):
        assert (ci_run / "figures" / name).stat().st_size > 10_000
    with h5py.File(ci_run / "results/columns/followers3_examples.h5") as f:
        assert [str(a) for a in f.attrs["agents"]][-1] == "follower_3"


def test_the_docs_formations_block_is_the_runs(formations_run):
    """The docs' formations block: each formation's expert, every method's normalised
    returns and each comparison verdict, as the run wrote them."""
    from auvpaper.docs.blocks import formations_block

    text = formations_block(formations_run)
    comparison = pd.read_csv(formations_run / "results/formations/comparison.csv")
    study = formations_run / "results/formations/ci_column2/results"
    experts = pd.read_csv(study / "summary/experts.csv")
    assert "- **ci_column2**: the expert's optimal snapshots return " in text
    assert "(leader / follower_1 / follower_2)" in text
    assert f"{experts.optimal_return_follower_2.mean():.0f} (leader" in text
    training = pd.read_csv(study / "summary/training.csv")
    for method in set(training.method):
        mean = training[(training.method == method) & (training.agent == "leader")]
        assert f"normalised final return {mean.normalised_final.mean():.3f} / " in text
    assert text.count("against the copied follower") == comparison.method.nunique()
    for r in comparison.itertuples():
        assert f"{r.verdict}" in text
