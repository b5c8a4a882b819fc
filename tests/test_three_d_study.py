"""The study on the 3-D tasks (config three_d_study, docs/three_d.md): the CI config's tiny chain
run as a Snakemake module trained on the ridge, its demonstrations with depth, its evaluation
on the 3-D tasks, its claims with C8 not applicable, the comparison beside the nominal
verdicts and the figure of trajectories in top and side views."""

import json
from pathlib import Path

import h5py
import pandas as pd
import pytest

from conftest import Processes, background, target_on_ci_copy

STUDY = "results/three_d/results"
TASKS = ["ridge", "surface", "closure_3d"]


@background("three_d_run")
def run_three_d(folder: Path, procs: Processes, earlier: dict) -> Path:
    """`snakemake three_d` in a copy of the finished CI run (its nominal study reused)."""
    return target_on_ci_copy("three_d", folder, procs, earlier["ci_run"].result())


@pytest.fixture(scope="session")
def three_d_run(_background):
    return _background["three_d_run"].result()


def test_the_3d_chain_trains_on_the_ridge_and_demonstrates_depth(three_d_run):
    with h5py.File(three_d_run / STUDY / "demos/e0/optimal.h5") as f:
        config = json.loads(f["config"][()])
        assert config["training"]["task"] == "ridge" and config["three_d"]["enabled"]
        g = f["episode_0"]
        assert g["observations/leader"].shape[1] == 15  # g, a, d_1..d_6, e_z, v_1..v_6
        assert g["attitudes/follower"].shape[1] == 3  # depth, roll, pitch
    curve = pd.read_csv(three_d_run / "results/three_d/results/experts/e0/train/curve.csv")
    assert len(curve) and curve.notna().all().all()


def test_the_3d_study_is_judged_on_its_tasks_beside_the_nominal_one(three_d_run):
    summary = pd.read_csv(three_d_run / STUDY / "eval/summary.csv")
    assert sorted(summary.task.unique()) == sorted(TASKS)
    table3 = pd.read_csv(three_d_run / STUDY / "table3.csv")
    assert set(table3.task) == set(TASKS)
    claims = pd.read_csv(three_d_run / STUDY / "claims.csv").set_index("claim")
    assert claims.loc["C8", "verdict"] == "not applicable"
    assert "ridge" in claims.loc["C5", "ours"] and "surface" in claims.loc["C9", "ours"]
    matrix = pd.read_csv(three_d_run / "results/three_d/claims_matrix.csv").set_index("claim")
    assert matrix.loc["C8", "three_d_verdict"] == "not applicable"
    assert matrix.loc["C8", "nominal_verdict"] != "not applicable"
    assert list(matrix.index) == [f"C{i}" for i in range(1, 12)]
    assert (three_d_run / "results/three_d/claims_matrix.md").read_text().count("| C") >= 11


def test_the_3d_trajectories_figure_is_drawn(three_d_run):
    for name in ("three_d.png", "three_d.pdf", "fig08.png"):
        assert (three_d_run / "results/three_d/figures" / name).stat().st_size > 10_000
