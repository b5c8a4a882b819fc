"""The learners and data for a leader and a column of n followers (issue 20 §2-3): agent counts
from the config, one HDF5 group and one discriminator per agent, the zero-shot column policy."""

import numpy as np
import pytest
import torch

from auvpaper.config import load_config
from auvpaper.env.batch import FormationBatch
from auvpaper.rl.policy import build_policy, column_policy
from conftest import CI_CONFIG

COLUMN = {"formation": {"followers": 2}}


@pytest.fixture(scope="module")
def ci_config():
    return load_config(CI_CONFIG)


def column_config(followers: int, **overrides):
    return load_config(CI_CONFIG, overrides={"formation": {"followers": followers}, **overrides})


def test_column_policy_copies_the_follower_to_every_position(ci_config):
    """In a 3-follower rollout every follower acts with the one-follower model's follower on its
    own observation, and the leader with its leader; the critics are copied the same way."""
    model_1 = build_policy(ci_config, generator=torch.Generator().manual_seed(5))
    config_3 = column_config(3)
    model_3 = column_policy(config_3, model_1)
    assert model_3.num_agents == 4 and model_3.num_actions == (5, 10, 10, 10)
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
    assert column_policy(ci_config, model_1).state_dict().keys() == model_1.state_dict().keys()
    for key, value in column_policy(ci_config, model_1).state_dict().items():
        assert torch.equal(value, model_1.state_dict()[key]), key


def test_column_policy_refuses_a_column_as_its_source():
    model_2 = build_policy(column_config(2))
    with pytest.raises(ValueError, match="one-follower policy"):
        column_policy(column_config(3), model_2)
