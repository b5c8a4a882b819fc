"""PPO correctness: GAE by hand (with a truncation and a termination) and a solved small problem."""

import copy

import numpy as np
import pytest
import torch

from auvpaper.config import PPOSettings
from auvpaper.rl import ppo
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.stacking import combine_agents

G, L = 0.9, 0.8


def test_gae_with_termination():
    r = np.array([1.0, 2.0, 3.0])
    v = np.array([0.5, 0.4, 0.3])
    nv = np.array([0.4, 0.3, 0.9])  # nv[2] is ignored: the episode terminated at t = 2
    term = np.array([0.0, 0.0, 1.0])
    adv = ppo.gae(r, v, nv, term, term, G, L)
    d2 = 3.0 - 0.3
    d1 = 2.0 + G * 0.3 - 0.4
    d0 = 1.0 + G * 0.4 - 0.5
    a2 = d2
    a1 = d1 + G * L * a2
    a0 = d0 + G * L * a1
    np.testing.assert_allclose(adv, [a0, a1, a2])


def test_gae_with_truncation_bootstraps_and_cuts():
    """Truncated at t = 1: bootstrap from V(final obs) = 0.7 and do not run into the next
    episode; the new episode at t = 2 bootstraps from the rollout's last next value."""
    r = np.array([1.0, 2.0, 3.0])
    v = np.array([0.5, 0.4, 0.3])
    nv = np.array([0.4, 0.7, 0.9])
    term = np.zeros(3)
    ended = np.array([0.0, 1.0, 0.0])
    adv = ppo.gae(r, v, nv, term, ended, G, L)
    a2 = 3.0 + G * 0.9 - 0.3
    a1 = 2.0 + G * 0.7 - 0.4  # nothing from t = 2
    a0 = (1.0 + G * 0.4 - 0.5) + G * L * a1
    np.testing.assert_allclose(adv, [a0, a1, a2])


def test_gae_broadcasts_over_agents_and_envs():
    r = np.ones((4, 2, 3))
    v = np.zeros((4, 2, 3))
    adv = ppo.gae(r, v, v, np.zeros((4, 1, 3)), np.zeros((4, 1, 3)), 1.0, 1.0)
    np.testing.assert_allclose(adv[:, 0, 0], [4, 3, 2, 1])


SETTINGS = PPOSettings(name="test", gamma=0.99, gae_lambda=0.95, clip=0.2, updates_per_episode=4,
                       minibatch_size=128, learning_rate=3e-3, adam_eps=1e-5, value_coef=0.5,
                       entropy_coef=0.0, max_grad_norm=0.5, normalize_advantages=True,
                       anneal_lr=False)


def test_ppo_solves_a_contextual_bandit():
    """One-step episodes: reward 1 for the action that the sign pattern of the observation
    names, else 0; the optimum is 1 per episode for both agents."""
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(0)
    model = ActorCritic(obs_size=3, num_actions=(4, 8), hidden=(32, 32), activation="relu")
    opt = ppo.make_optimizer(model, SETTINGS)

    def best(obs):  # (A, B, 3) -> (A, B): 2 sign bits of the first two features
        return (obs[..., 0] > 0).long() * 2 + (obs[..., 1] > 0).long()

    for _ in range(60):
        obs = torch.randn(2, 256, 3)
        actions, logp = model.act(obs)
        reward = (actions == best(obs)).float().numpy()
        with torch.no_grad():
            values = model.value(obs).numpy()
        ones = np.ones_like(reward)
        adv = ppo.gae(reward, values, values, ones, ones, SETTINGS.gamma, SETTINGS.gae_lambda)
        batch = ppo.Batch(obs, actions, logp, torch.as_tensor(adv, dtype=torch.float32),
                          torch.as_tensor(adv + values, dtype=torch.float32))
        ppo.update(model, opt, batch, SETTINGS, [8], [gen])
    test = torch.randn(2, 2000, 3)
    greedy, _ = model.act(test, greedy=True)
    accuracy = (greedy == best(test)).float().mean(1)
    assert (accuracy > 0.95).all(), accuracy
    assert greedy[0].max() < 4  # the leader never picks an action it does not have


def test_agents_do_not_share_parameters():
    model = ActorCritic(obs_size=3, num_actions=(4, 8), hidden=(16, 16), activation="relu")
    other = ActorCritic(obs_size=3, num_actions=(4, 8), hidden=(16, 16), activation="relu")
    mixed = ActorCritic(obs_size=3, num_actions=(4, 8), hidden=(16, 16), activation="relu")
    mixed.load_state_dict(combine_agents([model.state_dict(), other.state_dict()], [0, 1]))
    obs = torch.randn(2, 5, 3)
    lp_m, v_m = model(obs)
    lp_o, v_o = other(obs)
    lp_x, v_x = mixed(obs)
    torch.testing.assert_close(lp_x[0], lp_m[0])
    torch.testing.assert_close(lp_x[1], lp_o[1])
    torch.testing.assert_close(v_x, torch.stack([v_m[0], v_o[1]]))


@pytest.mark.parametrize("agent", [0, 1])
def test_an_agents_data_moves_only_its_own_parameters(agent):
    """The agents' losses are separate terms of separate networks: two updates whose batches
    differ only in one agent's rows (its advantages and returns) leave the other agent's
    parameters bit for bit the same, and move the agent's own. (Not "a zero advantage gives a
    zero step": the kernel's value of a row differs from ``model.value``'s in the last bits on
    some CPUs, and Adam scales such a tiny gradient up to a full step.)"""
    torch.manual_seed(1)
    model = ActorCritic(obs_size=3, num_actions=(4, 8), hidden=(16, 16), activation="relu")
    obs = torch.randn(2, 64, 3)
    actions, logp = model.act(obs)
    adv, returns = torch.randn(2, 64), torch.randn(2, 64)
    after = []
    for draw in (0, 1):
        adv_d, ret_d = adv.clone(), returns.clone()
        g = torch.Generator().manual_seed(10 + draw)
        adv_d[agent] = torch.randn(64, generator=g)
        ret_d[agent] = torch.randn(64, generator=g)
        m = copy.deepcopy(model)
        ppo.update(m, ppo.make_optimizer(m, SETTINGS), ppo.Batch(obs, actions, logp, adv_d,
                                                               ret_d),
                   SETTINGS, [3], [torch.Generator().manual_seed(0)])
        after.append(m.state_dict())
    other = 1 - agent
    for key, value in after[0].items():
        if key == "logit_mask":
            continue
        assert torch.equal(value[[other, 2 + other]], after[1][key][[other, 2 + other]]), key
        assert not torch.equal(value[[agent, 2 + agent]], after[1][key][[agent, 2 + agent]])


def test_a_masked_run_keeps_its_parameters_and_optimiser_state():
    """Two stacked runs; run 1 makes 2 steps, run 0 makes 5: run 1 is masked for the last 3, so
    its parameters, moments and step count are those after its own 2 steps."""
    from auvpaper.rl.stacking import run_state

    torch.manual_seed(2)
    model = ActorCritic(obs_size=3, num_actions=(4, 8) * 2, hidden=(16, 16), activation="relu")
    opt = ppo.make_optimizer(model, SETTINGS, runs=2)
    obs = torch.randn(4, 64, 3)
    actions, logp = model.act(obs)
    batch = ppo.Batch(obs, actions, logp, torch.randn(4, 64), torch.randn(4, 64))
    gens = [torch.Generator().manual_seed(0), torch.Generator().manual_seed(1)]
    ppo.update(model, opt, batch, SETTINGS, [3, 2], gens)
    after_two = run_state(model.state_dict(), 2, 1)
    moments = opt.run_state(1)
    stats = ppo.update(model, opt, batch, SETTINGS, [2, 0], gens)
    assert opt.steps == [5, 2]
    for key, value in run_state(model.state_dict(), 2, 1).items():
        assert torch.equal(value, after_two[key]), key
    for a, b in zip(opt.run_state(1)["exp_avg"] + opt.run_state(1)["exp_avg_sq"],
                    moments["exp_avg"] + moments["exp_avg_sq"], strict=True):
        assert torch.equal(a, b)
    assert torch.isnan(stats[2:]).all() and not torch.isnan(stats[:2]).any()


def test_inverse_cdf_sampling_follows_the_policy():
    torch.manual_seed(3)
    model = ActorCritic(obs_size=3, num_actions=(4, 8), hidden=(16, 16), activation="relu")
    obs = torch.randn(2, 1, 3).expand(2, 20000, 3)
    u = torch.rand(2, 20000, generator=torch.Generator().manual_seed(0))
    actions, logp = model.sample(obs, u)
    probs = model.log_probs(obs[:, :1]).exp()[:, 0]
    for agent, k in ((0, 4), (1, 8)):
        freq = torch.bincount(actions[agent], minlength=8).float() / 20000
        torch.testing.assert_close(freq, probs[agent], atol=0.02, rtol=0)
        assert actions[agent].max() < k
    edge = model.sample(obs[:, :1], torch.full((2, 1), 1.0 - 1e-7))[0]
    assert edge.tolist() == [[3], [7]]  # a draw near 1 never leaves the action table


@pytest.mark.parametrize("batch", [1, 128])
def test_actor_log_probs_are_the_full_forwards_bit_for_bit(batch):
    """``log_probs`` runs the actors only (acting, behaviour cloning); its numbers and gradients
    are those of the full actor-critic forward, so evaluations and BC runs do not change."""
    torch.manual_seed(0)
    model = ActorCritic(obs_size=12, num_actions=(5, 10), hidden=(64, 64), activation="relu")
    obs = torch.randn(2, batch, 12)
    grads = []
    for logp in (lambda: model.forward(obs)[0], lambda: model.log_probs(obs)):
        model.zero_grad()
        out = logp()
        (out * torch.randn(out.shape, generator=torch.Generator().manual_seed(1))).sum().backward()
        grads.append((out.detach(), [p.grad.clone() for p in model.parameters()]))
    (full, full_grads), (actors, actor_grads) = grads
    assert torch.equal(full, actors)
    assert all(torch.equal(a, b) for a, b in zip(full_grads, actor_grads, strict=True))
