"""The learners and data for a leader and a column of n followers (docs/formations.md): agent counts
from the config, one HDF5 group and one discriminator per agent, the zero-shot column policy."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pandas as pd
import pytest
import torch

from auvpaper.config import load_config
from auvpaper.data.demos import DemoFileError, load_demos
from auvpaper.env.batch import FormationBatch
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl import expert_selection as experts
from auvpaper.rl.actors import Actors
from auvpaper.rl.bc import train_bc
from auvpaper.rl.magail import MagailHook
from auvpaper.rl.policy import build_policy, column_policy, load_policy, policy_from_state
from auvpaper.rl.train import RunSpec, train, train_group
from conftest import CI_CONFIG

COLUMN_AGENTS = ("leader", "follower_1", "follower_2")
SMALL = {"training": {"num_envs": 4, "rollout_steps": 16}, "networks": {"hidden": [16, 16]},
         "magail": {"discriminator": {"hidden": [16, 16]}}}


@pytest.fixture(scope="module")
def ci_config():
    return load_config(CI_CONFIG)


def column_config(followers: int, **overrides):
    return load_config(CI_CONFIG, overrides={"formation": {"followers": followers}, **overrides})


@pytest.fixture(scope="module")
def column():
    """The CI config with a leader and 2 followers, small networks."""
    return column_config(2, **SMALL)


def spec(config, seed=3, episodes=12, every=6, run="expert"):
    return RunSpec(run=run, seed=seed, ppo=config.ppo["expert"], episodes=episodes,
                   checkpoint_every=every)


@pytest.fixture(scope="module")
def expert_dir(column, tmp_path_factory):
    """An IPPO expert of the 2-follower formation (a few episodes)."""
    out = tmp_path_factory.mktemp("column_expert")
    train(column, spec(column), out)
    return out


@pytest.fixture(scope="module")
def demo_file(column, expert_dir):
    """The optimal expert's demonstrations, chosen by expert selection over 3 agents."""
    choices = experts.select(column, expert_dir / "snapshots.pt", expert_dir / "selection.csv",
                             expert_dir / "candidates.csv")
    path = expert_dir / "optimal.h5"
    experts.export(column, expert_dir / "snapshots.pt", choices["optimal"], path)
    return path


def test_ippo_trains_a_column_and_its_checkpoint_has_every_agent(column, expert_dir):
    curve = pd.read_csv(expert_dir / "curve.csv")
    assert [c for c in curve.columns if c.startswith("return_")] == [
        f"return_{a}" for a in COLUMN_AGENTS]
    assert len(curve) == 12 and curve[["return_follower_1", "return_follower_2"]].notna().all(
        axis=None)
    assert tuple(pd.read_csv(expert_dir / "diagnostics.csv").agent.unique()) == COLUMN_AGENTS
    model = load_policy(column, expert_dir / "final.pt")
    assert model.num_agents == 3 and model.num_actions == (5, 10, 10)
    meta = ckpt.load(expert_dir / "final.pt")["meta"]
    assert tuple(meta["policy"]["actions"]) == COLUMN_AGENTS
    with pytest.raises(ckpt.CheckpointError, match="actions"):  # a one-follower config
        load_policy(load_config(CI_CONFIG, overrides=SMALL), expert_dir / "final.pt")


def test_a_column_run_is_the_same_alone_and_in_a_group(column, expert_dir, tmp_path):
    """Stacked runs of 3 agents each: seed 3 beside seed 8 trains as it does alone."""
    dirs = [tmp_path / "seed8", tmp_path / "seed3"]
    train_group(column, [spec(column, seed=8), spec(column, seed=3)], dirs)
    cols = [c for c in pd.read_csv(expert_dir / "curve.csv").columns if c != "wall_s"]
    pd.testing.assert_frame_equal(pd.read_csv(expert_dir / "curve.csv")[cols],
                                  pd.read_csv(dirs[1] / "curve.csv")[cols])
    a, b = ckpt.load(expert_dir / "final.pt")["model"], ckpt.load(dirs[1] / "final.pt")["model"]
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_expert_selection_and_demonstrations_of_a_column(column, expert_dir, demo_file):
    selection = pd.read_csv(expert_dir / "selection.csv")
    for name, g in selection.groupby("selection"):
        assert tuple(g.agent) == COLUMN_AGENTS
        leader, follower = getattr(column.experts.targets, name)
        assert g.target.tolist() == [leader, follower, follower]  # every follower: its target
    chosen = experts.read_selection(expert_dir / "selection.csv")["optimal"]
    assert len(chosen.episodes) == 3
    with h5py.File(demo_file) as f:
        assert list(f.attrs["agents"]) == list(COLUMN_AGENTS)
        assert set(f["episode_0/observations"]) == set(COLUMN_AGENTS)
        assert json.loads(f.attrs["action_spaces"])["follower_2"]["n"] == 10
        for a, ep in zip(COLUMN_AGENTS, chosen.episodes, strict=True):
            assert f.attrs[f"{a}_checkpoint_episode"] == ep
    d = load_demos(demo_file)
    assert d.agents == COLUMN_AGENTS and d.returns.shape == (column.demos.episodes, 3)
    for a in COLUMN_AGENTS:
        assert len(d.obs[a]) == len(d.actions[a]) == d.lengths.sum()
    with pytest.raises(ValueError, match="formation"):
        MagailHook(load_config(CI_CONFIG), [d], "balanced", [1], 4)


def test_magail_trains_one_discriminator_per_agent(column, demo_file, tmp_path):
    demos = load_demos(demo_file)
    seeds = [4, 6]
    # uniform expert sampling: a 12-episode expert's demonstrations need not show every
    # follower an obstacle, which balanced sampling requires (its per-agent groups are
    # tested in test_magail.py)
    hook = MagailHook(column, [demos, demos], "uniform", seeds, column.training.num_envs)
    dirs = [tmp_path / f"seed{s}" for s in seeds]
    train_group(column, [spec(column, seed=s, episodes=8, every=4, run="magail")
                         for s in seeds], dirs, hook=hook)
    for d in dirs:
        disc = ckpt.load(d / "discriminator.pt")["discriminator"]
        assert all(v.shape[0] == 3 for v in disc.values())  # one network per agent
        table = pd.read_csv(d / "discriminator.csv")
        assert tuple(table.agent.unique()) == COLUMN_AGENTS
        assert table.loss.notna().all()
        assert load_policy(column, d / "final.pt").num_agents == 3


def test_bc_clones_every_agent_of_a_column(column, demo_file, tmp_path):
    curve = train_bc(column, load_demos(demo_file), seed=1, out_dir=tmp_path)
    assert [c for c in curve.columns if c.startswith("return_")] == [
        f"return_{a}" for a in COLUMN_AGENTS]
    meta = ckpt.load(tmp_path / "final.pt")["meta"]
    assert len(meta["train_accuracy"]) == 3
    assert load_policy(column, tmp_path / "final.pt").num_agents == 3
    with pytest.raises(DemoFileError, match="formation"):
        train_bc(column_config(3), load_demos(demo_file), seed=1, out_dir=tmp_path / "x")


def test_demos_inspect_lists_every_agent(demo_file):
    proc = subprocess.run([sys.executable, "-m", "auvpaper.cli", "demos", "inspect",
                           str(demo_file)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    listed = [line.split()[0] for line in proc.stdout.splitlines()[1:4]]
    assert listed == list(COLUMN_AGENTS)
    info = json.loads(subprocess.run(
        [sys.executable, "-m", "auvpaper.cli", "demos", "inspect", str(demo_file), "--json"],
        capture_output=True, text=True, check=True).stdout)
    assert tuple(info["agents"]) == COLUMN_AGENTS
    assert {f"{a}_checkpoint_episode" for a in COLUMN_AGENTS} <= set(info["attrs"])


def test_column_policy_copies_the_follower_to_every_position(ci_config):
    """In a 3-follower rollout every follower acts with the one-follower model's follower on its
    own observation, and the leader with its leader; the critics are copied the same way."""
    model_1 = build_policy(ci_config, generator=torch.Generator().manual_seed(5))
    config_3 = column_config(3)
    actors_3 = column_policy(config_3, Actors.of(model_1))
    assert actors_3.num_agents == 4 and list(actors_3.last_action) == [4, 9, 9, 9]
    model_3 = policy_from_state(config_3, {k: torch.from_numpy(v) for k, v in
                                           actors_3.state_dict().items()}, "column")
    env = FormationBatch(6, config=config_3)
    out = env.reset(seed=11)
    rng = np.random.default_rng(0)
    for _ in range(15):
        obs = torch.as_tensor(out.obs_norm, dtype=torch.float32).transpose(0, 1)  # (A, N, obs)
        logp_3, value_3 = model_3(obs)
        for k in range(1, 4):
            logp_1, value_1 = model_1(obs[[0, k]])
            torch.testing.assert_close(logp_3[[0, k]], logp_1, rtol=0, atol=0)
            torch.testing.assert_close(value_3[[0, k]], value_1, rtol=0, atol=0)
        out = env.step(*(rng.integers(0, a, env.num_envs) for a in env.num_actions))
        if out.done.any():
            out = env.reset_done()
    same = column_policy(ci_config, Actors.of(model_1)).state_dict()
    assert same.keys() == model_1.state_dict().keys()
    for key, value in same.items():
        np.testing.assert_array_equal(value, model_1.state_dict()[key].numpy(), err_msg=key)


def test_column_policy_refuses_a_column_as_its_source():
    model_2 = build_policy(column_config(2))
    with pytest.raises(ValueError, match="one-follower policy"):
        column_policy(column_config(3), Actors.of(model_2))
