"""MAPPO (method kind ``mappo``: IPPO with centralised critics) and runs that start from another
method's policy (``methods.{name}.init``, e.g. MAGAIL from behaviour cloning)."""

import copy
import re

import numpy as np
import pytest
import torch

from auvpaper.config import ConfigError, load_config
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl import ppo
from auvpaper.rl.networks import ActorCritic, joint_observations
from auvpaper.rl.policy import build_policy, load_policy, obs_size
from auvpaper.rl.runs import run_group
from auvpaper.rl.train import RunSpec, _start, train_group

SMALL = {"training": {"num_envs": 4, "rollout_steps": 16}}


def test_joint_observations_put_each_agents_own_observation_first():
    obs = np.arange(2 * 3 * 2, dtype=np.float32).reshape(2, 3, 2)  # (rows, agents, q)
    joint = joint_observations(obs)
    assert joint.shape == (2, 3, 6)
    np.testing.assert_array_equal(joint[1, 0], obs[1].ravel())
    np.testing.assert_array_equal(joint[1, 1], np.concatenate([obs[1, 1], obs[1, 0], obs[1, 2]]))
    np.testing.assert_array_equal(joint[1, 2], np.concatenate([obs[1, 2], obs[1, 0], obs[1, 1]]))


def test_mappo_actors_stay_decentralised_and_evaluate_as_a_local_policy(tmp_path):
    """After training, the actors' weights on the other agents' observations are still exactly
    zero (they see only their own), the critics' are not; final.pt holds the executable policy
    on the local observation (loaded as any method's) and the trained centralised model; a run
    is the same alone and in a group."""
    config = load_config(overrides=SMALL)
    specs = [RunSpec(run="mappo", seed=s, ppo=config.ppo["paper"], episodes=24,
                     checkpoint_every=12, critic="centralised") for s in (1, 2)]
    curves = train_group(config, specs, [tmp_path / "s1", tmp_path / "s2"])
    q, agents = obs_size(config), len(config.agents)
    data = ckpt.load(tmp_path / "s1" / "final.pt", required=("model", "centralised"))
    wide = data["centralised"]["nets.weights.0"]
    assert wide.shape[1] == agents * q
    assert torch.equal(wide[:agents, q:], torch.zeros_like(wide[:agents, q:]))
    assert wide[agents:, q:].abs().max() > 0
    policy = load_policy(config, tmp_path / "s1" / "final.pt")
    trained = build_policy(config, centralised=True)
    trained.load_state_dict(data["centralised"])
    local = torch.randn(agents, 50, q, generator=torch.Generator().manual_seed(0))
    joint = torch.from_numpy(joint_observations(local.transpose(0, 1).numpy())).transpose(0, 1)
    torch.testing.assert_close(policy.log_probs(local), trained.log_probs(joint.contiguous()))
    alone = train_group(config, specs[:1], [tmp_path / "alone"])[0]
    assert alone.drop(columns="wall_s").equals(curves[0].drop(columns="wall_s"))


def test_the_ppo_kernel_matches_autograd_with_centralised_critics():
    """The compiled update and the autograd reference agree for a model whose actors see the
    first 8 of 16 inputs; neither moves the actors' weights on the other 8."""
    kernel = ActorCritic(16, (5, 10), (32, 32), "relu", torch.Generator().manual_seed(3),
                         actor_inputs=8)
    with torch.no_grad():
        kernel.nets.weights[0][:2, 8:] = 0.0
    reference = copy.deepcopy(kernel)
    settings = load_config().ppo["paper"]
    opt_k = ppo.make_optimizer(kernel, settings)
    opt_r = ppo.make_optimizer(reference, settings)
    g = torch.Generator().manual_seed(1)
    obs = torch.randn(2, 192, 16, generator=g)
    actions = torch.randint(0, 5, (2, 192), generator=g)
    with torch.no_grad():
        logp = kernel.log_probs(obs).gather(-1, actions.unsqueeze(-1)).squeeze(-1)
    batch = ppo.Batch(obs, actions, logp, 3 * torch.randn(2, 192, generator=g),
                      50 * torch.randn(2, 192, generator=g))
    stats_k = ppo.update(kernel, opt_k, batch, settings, [5],
                         [torch.Generator().manual_seed(2)])
    draws = ppo.minibatch_draws([torch.Generator().manual_seed(2)], [5], 2, 192)
    stats_r = ppo.update_autograd(reference, opt_r, batch, settings, [5], draws)
    np.testing.assert_allclose(stats_k.numpy(), stats_r.numpy(), rtol=2e-4, atol=1e-5)
    for key, value in kernel.state_dict().items():
        np.testing.assert_allclose(value.numpy(), reference.state_dict()[key].numpy(),
                                   rtol=1e-4, atol=2e-6, err_msg=key)
    for model in (kernel, reference):
        assert torch.equal(model.nets.weights[0][:2, 8:], torch.zeros(2, 8, 32))


def test_a_run_that_starts_from_another_policy_takes_its_actors_and_keeps_fresh_critics(
        tmp_path):
    config = load_config(overrides=SMALL)
    source = build_policy(config, generator=torch.Generator().manual_seed(99)).state_dict()
    spec = RunSpec(run="ippo", seed=4, ppo=config.ppo["paper"], episodes=4, checkpoint_every=4)
    fresh = _start(config, [spec], [tmp_path / "a"]).model.state_dict()
    started = _start(config, [spec], [tmp_path / "b"], initial=[source]).model.state_dict()
    agents = len(config.agents)
    for key, value in started.items():
        if key.startswith("nets."):
            assert torch.equal(value[:agents], source[key][:agents]), key  # the actors
            assert torch.equal(value[agents:], fresh[key][agents:]), key  # the run's critics


def test_run_group_starts_magail_from_the_bc_policy_of_each_seed(tmp_path, monkeypatch):
    """``methods.{name}.init``: run_group loads each seed's policy (checked against the config)
    and hands it to the trainer; a method with init but no policy is an error naming the key."""
    config = load_config(overrides={**SMALL, "methods": {
        "ippo_from_bc": {"kind": "ippo", "ppo": "paper", "init": "bc"}}})
    policy = build_policy(config, generator=torch.Generator().manual_seed(5))
    path = tmp_path / "bc_final.pt"
    ckpt.save(path, {"meta": {}, "model": policy.state_dict()})
    seen = {}

    def fake_train_group(config, specs, out_dirs, threads=1, hook=None, initial=None):
        seen["initial"] = initial
        return []

    monkeypatch.setattr("auvpaper.rl.runs.train_group", fake_train_group)
    run_group(config, "ippo_from_bc", [1], [tmp_path / "run"], init_paths=[path])
    assert torch.equal(seen["initial"][0]["nets.weights.0"], policy.state_dict()["nets.weights.0"])
    with pytest.raises(ConfigError, match=r"methods\.ippo_from_bc\.init"):
        run_group(config, "ippo_from_bc", [1], [tmp_path / "run"])


@pytest.mark.parametrize("spec,message", [
    ({"kind": "bc", "demos": "optimal", "init": "ippo"}, "a bc method cannot start from"),
    ({"kind": "ippo", "ppo": "paper", "init": "nope"}, "not another key of methods"),
    ({"kind": "ippo", "ppo": "paper", "init": "bad"}, "not another key of methods"),
])
def test_a_bad_init_is_refused_naming_the_key(spec, message):
    with pytest.raises(ConfigError, match=message) as err:
        load_config(overrides={"methods": {"bad": spec}})
    assert "methods.bad.init" in str(err.value)


def test_mappo_is_a_method_kind_of_the_config():
    config = load_config(overrides={"methods": {"mappo": {"kind": "mappo", "ppo": "paper"}}})
    assert config.methods["mappo"].kind == "mappo"
    with pytest.raises(ConfigError, match="needs 'ppo'"):
        load_config(overrides={"methods": {"mappo": {"kind": "mappo"}}})


def test_the_methods_target_trains_only_the_new_methods_beside_the_nominal_runs():
    """`snakemake methods` (config more_methods): its study trains MAPPO and MAGAIL-from-BC and
    reads every paper method's runs, the experts and their evaluation from the nominal study;
    the initialised method's jobs take the nominal BC policies of their seeds as inputs."""
    from conftest import run_snakemake

    dry = run_snakemake("-n", "--cores", "2", "methods", "--configfile", "tests/config-ci.yaml")
    assert dry.returncode == 0, dry.stderr[-3000:]
    jobs = re.findall(r"^rule (\S+):", dry.stdout + dry.stderr, flags=re.M)
    module = sorted(j for j in jobs if j.startswith("more_methods_train_"))
    assert module == ["more_methods_train_magail_bc_init_seeds1-2",
                      "more_methods_train_mappo_seeds1-2"], module
    assert not any(j.startswith(("more_methods_train_expert", "more_methods_select",
                                 "more_methods_export")) for j in jobs)
    log = dry.stdout + dry.stderr
    block = log[log.index("rule more_methods_train_magail_bc_init"):]
    inputs = block[: block.index("\n    output:")]
    assert "results/runs/bc/seed1/final.pt" in inputs and "results/methods/" not in inputs
    # the curves figure: the paper's IPPO and MAGAIL runs read in place, the new ones its own
    block = log[log.index("rule fig_methods:"):]
    inputs = block[: block.index("\n    output:")]
    for run in ("results/runs/ippo/seed1", "results/runs/magail_optimal/seed2",
                "results/methods/results/runs/mappo/seed1",
                "results/methods/results/runs/magail_bc_init/seed2"):
        assert f" {run}/curve.csv" in inputs, run
    assert "results/methods/results/runs/ippo" not in inputs


def test_mappo_trains_a_column_of_two_followers(tmp_path):
    """With n followers every critic sees all n + 1 observations; the policy loads as the
    column's."""
    from auvpaper.config import with_followers

    config = with_followers(load_config(overrides=SMALL), 2)
    spec = RunSpec(run="mappo", seed=1, ppo=config.ppo["paper"], episodes=12,
                   checkpoint_every=6, critic="centralised")
    train_group(config, [spec], [tmp_path / "run"])
    data = ckpt.load(tmp_path / "run" / "final.pt", required=("centralised",))
    assert data["centralised"]["nets.weights.0"].shape[1] == 3 * obs_size(config)
    assert load_policy(config, tmp_path / "run" / "final.pt").num_agents == 3
