"""The Actors the jobs that only play episodes hold (rl.actors): the same actions as the torch
ActorCritic they were saved from, checked like it, and loaded and played without torch."""

import subprocess
import sys

import numpy as np
import pytest
import torch

from auvpaper.config import load_config
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.actors import Actors
from auvpaper.rl.policy import (
    actors_from_state,
    build_policy,
    load_actors,
    load_policy,
    obs_size,
    state_shapes,
)
from auvpaper.rl.stacking import stack_runs
from conftest import CI_CONFIG


@pytest.fixture(scope="module")
def ci():
    return load_config(CI_CONFIG)


@pytest.fixture(scope="module")
def final(ci, tmp_path_factory):
    """A final.pt as training writes it (a fresh network with its recorded meta)."""
    from auvpaper.rl.policy import policy_meta

    path = tmp_path_factory.mktemp("actors") / "final.pt"
    model = build_policy(ci, generator=torch.Generator().manual_seed(3))
    ckpt.save(path, {"model": model.state_dict(), "meta": {"policy": policy_meta(ci)}})
    return path


@pytest.mark.parametrize("greedy", [False, True])
def test_loaded_actors_act_as_the_torch_policy(ci, final, greedy):
    """Sampled (the compiled kernel) and arg-max, bit for bit, on many observations."""
    model, actors = load_policy(ci, final), load_actors(ci, final)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(2, 500, obs_size(ci))).astype(np.float32)
    uniform = rng.random((2, 500), dtype=np.float32)
    expected, _ = model.act(torch.from_numpy(obs), greedy=greedy,
                            uniform=torch.from_numpy(uniform))
    np.testing.assert_array_equal(actors.act(obs, greedy, uniform), expected.numpy())
    assert actors.num_agents == model.num_agents
    assert list(actors.last_action + 1) == list(model.num_actions)


@pytest.mark.parametrize("followers,runs", [(1, 1), (1, 3), (3, 2)])
def test_state_shapes_are_those_of_the_built_network(followers, runs):
    from auvpaper.config import with_followers

    config = with_followers(load_config(CI_CONFIG), followers, "test")
    built = build_policy(config, runs).state_dict()
    assert state_shapes(config, runs) == {k: tuple(v.shape) for k, v in built.items()}


def test_a_state_that_does_not_fit_is_refused_by_name(ci, final):
    state = ckpt.load_arrays(final)["model"]
    wider = load_config(CI_CONFIG, overrides={"networks": {"hidden": [16, 16]}})
    with pytest.raises(ckpt.CheckpointError, match=r"nets\.weights\.0 has shape"):
        actors_from_state(wider, state, final)
    with pytest.raises(ckpt.CheckpointError, match="config key networks"):
        actors_from_state(ci, {k: v for k, v in state.items() if k != "logit_mask"}, final)
    with pytest.raises(ckpt.CheckpointError, match="config key networks"):
        actors_from_state(ci, stack_runs([state, state]), final)  # two runs, read as one


def test_actors_of_a_torch_policy_share_its_parameters(ci):
    """A learner's rollout (BC's learning curve) reads the live parameters, not a copy."""
    model = build_policy(ci)
    actors = Actors.of(model)
    with torch.no_grad():
        model.nets.weights[0].add_(1.0)
    np.testing.assert_array_equal(actors.ws[0], model.nets.weights[0].detach().numpy())


def test_a_job_that_plays_episodes_never_loads_torch(final):
    """Loading a final policy and playing sampled episodes, in a fresh process."""
    code = f"""
import sys
from auvpaper.config import load_config
from auvpaper.rl.policy import load_actors
from auvpaper.rl.rollout import rollout
config = load_config({str(CI_CONFIG)!r})
episodes = rollout(config, load_actors(config, {str(final)!r}), 2, seed=1, greedy=False,
                   num_envs=2)
assert len(episodes) == 2
assert "torch" not in sys.modules, "torch was loaded"
print("ok")
"""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "ok"
