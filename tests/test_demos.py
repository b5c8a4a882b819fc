"""Demonstration files: round trip, inspection and named errors for bad files."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest
import torch

from auvpaper.config import load_config
from auvpaper.data import DemoFileError, inspect, load_demos, write_demos
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.rollout import rollout
from conftest import CI_CONFIG


@pytest.fixture(scope="module")
def episodes():
    config = load_config(CI_CONFIG)
    torch.manual_seed(0)
    model = ActorCritic.from_config(config, 8, (5, 10))
    return config, rollout(config, model, episodes=4, seed=7, greedy=False, record=True)


@pytest.fixture()
def demo_file(tmp_path, episodes):
    config, eps = episodes
    path = tmp_path / "demos.h5"
    write_demos(path, eps, config, seed=7, metadata={"selection": "optimal"})
    return path


def test_round_trip(demo_file, episodes):
    config, eps = episodes
    d = load_demos(demo_file)
    assert len(d.lengths) == 4 and d.lengths.tolist() == [e.length for e in eps]
    for k, agent in enumerate(("leader", "follower")):
        obs = np.concatenate([e.trace["obs"][k][:-1] for e in eps])
        np.testing.assert_array_equal(d.obs[agent], obs)
        np.testing.assert_array_equal(d.actions[agent],
                                      np.concatenate([e.trace["actions"][k] for e in eps]))
        np.testing.assert_array_equal(d.obstacle_detected[agent], (obs[:, 2:] < 25.0).any(1))
        np.testing.assert_allclose(d.returns[:, k], [e.returns[k] for e in eps])
        # the rewards of each episode add up to its return
        sums = [d.rewards[agent][d.episode == e.index].sum() for e in eps]
        np.testing.assert_allclose(sums, d.returns[:, k])
    assert d.attrs["selection"] == "optimal" and d.attrs["format_version"] == 1
    assert json.loads(d.attrs["action_spaces"])["follower"]["n"] == 10
    with h5py.File(demo_file) as f:
        assert json.loads(f["config"][()])["sim"]["control_period_s"] == 0.4
        assert f["episode_0/observations/leader"].shape[0] == eps[0].length + 1
        assert f.attrs["config_sha256"] == config.sha256()
        # demonstrations keep the simulator's float64 (training reads them)
        assert f.attrs["float_dtype"] == "float64"
        assert {f[f"episode_0/{n}/leader"].dtype for n in (
            "observations", "rewards", "positions", "headings")} == {np.dtype("float64")}


def test_files_are_written_in_the_hdf5_1_10_format(demo_file):
    # superblock version 3 is the format of HDF5 1.10 (compact headers: ~2.5x smaller files of
    # many small datasets than the default's version 0); byte 8, after the 8-byte signature
    head = demo_file.read_bytes()[:9]
    assert head[:8] == b"\x89HDF\r\n\x1a\n" and head[8] == 3


def test_inspect_cli(demo_file):
    proc = subprocess.run([sys.executable, "-m", "auvpaper.cli", "demos", "inspect",
                           str(demo_file), "--json"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["episodes"] == 4 and info["steps"] > 0
    assert set(info["agents"]) == {"leader", "follower"}
    assert {"mean_return", "std_return", "obstacle_share"} <= set(info["agents"]["leader"])
    assert 0.0 <= info["success_rate"] <= 1.0
    assert info == {**inspect(demo_file), "file": str(demo_file)}


def test_missing_file(tmp_path):
    with pytest.raises(DemoFileError, match="does not exist"):
        load_demos(tmp_path / "nope.h5")


def test_truncated_file(demo_file, tmp_path):
    cut = tmp_path / "cut.h5"
    cut.write_bytes(demo_file.read_bytes()[: demo_file.stat().st_size // 3])
    with pytest.raises(DemoFileError, match=f"{cut}.*(truncated or corrupt|cannot be read)"):
        load_demos(cut)


def test_missing_dataset_is_named(demo_file):
    with h5py.File(demo_file, "a") as f:
        del f["episode_2/actions/follower"]
    with pytest.raises(DemoFileError, match="missing dataset /episode_2/actions/follower"):
        load_demos(demo_file)


def test_wrong_format_version(demo_file):
    with h5py.File(demo_file, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(DemoFileError, match="format_version is 99"):
        load_demos(demo_file)


def test_cli_error_names_the_file(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "auvpaper.cli", "demos", "inspect",
                           str(tmp_path / "x.h5")], capture_output=True, text=True)
    assert proc.returncode == 2 and "x.h5 does not exist" in proc.stderr
    assert "Traceback" not in proc.stderr
