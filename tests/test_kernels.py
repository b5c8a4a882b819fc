"""The compiled updates (auvpaper.rl.kernels) against their torch-autograd references."""

import copy

import numpy as np
import pytest
import torch

from auvpaper.config import PPOSettings
from auvpaper.rl import discriminator, ppo
from auvpaper.rl.discriminator import Discriminators
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.optim import StackedAdam

SETTINGS = PPOSettings(name="test", gamma=0.99, gae_lambda=0.95, clip=0.2, updates_per_episode=9,
                       minibatch_size=64, learning_rate=1e-3, adam_eps=1e-5, value_coef=0.5,
                       entropy_coef=0.01, max_grad_norm=0.5, normalize_advantages=True,
                       anneal_lr=False)
RUNS, AGENTS, PAIRS = 2, 2, 192


def _batch(model: ActorCritic, seed: int) -> ppo.Batch:
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(RUNS * AGENTS, PAIRS, 8, generator=g)
    actions = torch.randint(0, 5, (RUNS * AGENTS, PAIRS), generator=g)
    with torch.no_grad():
        logp = model.log_probs(obs).gather(-1, actions.unsqueeze(-1)).squeeze(-1)
    return ppo.Batch(obs, actions, logp + 0.2 * torch.randn(logp.shape, generator=g),
                     3 * torch.randn(RUNS * AGENTS, PAIRS, generator=g),
                     50 * torch.randn(RUNS * AGENTS, PAIRS, generator=g))


@pytest.mark.parametrize("activation", ["relu", "tanh"])
def test_ppo_kernel_matches_autograd(activation):
    """Three rollouts' updates, the second with one run masked: the same parameters, moments,
    step counts and diagnostics as torch autograd with torch's fused Adam, to float32 rounding;
    the masked run's state is untouched bit for bit by both."""
    kernel = ActorCritic(8, (5, 10) * RUNS, (32, 32), activation, torch.Generator().manual_seed(3))
    reference = copy.deepcopy(kernel)
    opt_k = ppo.make_optimizer(kernel, SETTINGS, runs=RUNS)
    opt_r = ppo.make_optimizer(reference, SETTINGS, runs=RUNS)
    opt_k.lr[1] = opt_r.lr[1] = 5e-4  # per-run learning rates
    gens_k = [torch.Generator().manual_seed(s) for s in (1, 2)]
    gens_r = [torch.Generator().manual_seed(s) for s in (1, 2)]
    for rollout, counts in enumerate(([4, 6], [3, 0], [5, 2])):
        batch = _batch(kernel, rollout)
        before = {k: v.clone() for k, v in kernel.state_dict().items()}
        stats_k = ppo.update(kernel, opt_k, batch, SETTINGS, counts, gens_k)
        draws = ppo.minibatch_draws(gens_r, counts, AGENTS, PAIRS)
        stats_r = ppo.update_autograd(reference, opt_r, batch, SETTINGS, counts, draws)
        np.testing.assert_allclose(stats_k.numpy(), stats_r.numpy(), rtol=2e-4, atol=1e-5)
        for key, value in kernel.state_dict().items():
            np.testing.assert_allclose(value.numpy(), reference.state_dict()[key].numpy(),
                                       rtol=1e-4, atol=2e-6, err_msg=key)
        if counts[1] == 0:  # run 1's actor rows 2, 3 and critic rows 6, 7
            for key, value in kernel.state_dict().items():
                if key.startswith("nets."):
                    assert torch.equal(value[[2, 3, 6, 7]], before[key][[2, 3, 6, 7]]), key
            assert torch.isnan(stats_k[2:]).all()
    assert opt_k.steps == opt_r.steps == [12, 8]
    for m_k, m_r in zip(opt_k.exp_avg_sq, opt_r.exp_avg_sq, strict=True):
        np.testing.assert_allclose(m_k.numpy(), m_r.numpy(), rtol=1e-3, atol=1e-9)


class _Sampler:
    """Expert pairs without demonstrations: random observations and leader actions."""

    def __init__(self, generator):
        self.generator = generator

    def sample(self, size, flags=False, steps=None):
        shape = (size,) if steps is None else (steps, size)
        return (torch.randn(AGENTS, *shape, 8, generator=self.generator),
                torch.randint(0, 5, (AGENTS, *shape), generator=self.generator))


def test_discriminator_kernel_matches_autograd():
    """The compiled and autograd discriminator steps give the same networks, moments, step
    counts and diagnostics; a run with no steps is untouched by both."""
    kernel = Discriminators(8, (5, 10) * RUNS, (16, 16), generator=torch.Generator().manual_seed(9))
    reference = copy.deepcopy(kernel)
    opt_k = StackedAdam(kernel.parameters(), RUNS, 1e-3, eps=1e-8, agents=AGENTS)
    opt_r = StackedAdam(reference.parameters(), RUNS, 1e-3, eps=1e-8, agents=AGENTS)
    gens_k = [torch.Generator().manual_seed(j) for j in range(RUNS)]
    gens_r = [torch.Generator().manual_seed(j) for j in range(RUNS)]
    samplers_k, samplers_r = [_Sampler(g) for g in gens_k], [_Sampler(g) for g in gens_r]
    g = torch.Generator().manual_seed(4)
    obs = torch.randn(RUNS * AGENTS, 64, 8, generator=g)
    actions = torch.randint(0, 5, (RUNS * AGENTS, 64), generator=g)
    for counts in ([6, 3], [0, 4]):
        before = {k: v.clone() for k, v in kernel.state_dict().items()}
        stats_k = discriminator.update(kernel, opt_k, obs, actions, counts, gens_k, samplers_k, 32)
        batches = discriminator.minibatch_pairs(gens_r, samplers_r, counts, AGENTS, 64, 8, 32)
        stats_r = discriminator.update_autograd(reference, opt_r, obs, actions, counts, batches)
        np.testing.assert_allclose(stats_k.numpy(), stats_r.numpy(), rtol=1e-4, atol=1e-5)
        for key, value in kernel.state_dict().items():
            np.testing.assert_allclose(value.numpy(), reference.state_dict()[key].numpy(),
                                       rtol=1e-4, atol=2e-6, err_msg=key)
            if counts[0] == 0:  # run 0's rows 0, 1 untouched
                assert torch.equal(value[:2], before[key][:2]), key
        if counts[0] == 0:
            assert torch.isnan(stats_k[:2]).all() and torch.isnan(stats_r[:2]).all()
    assert opt_k.steps == opt_r.steps == [6, 7]
    for m_k, m_r in zip(opt_k.exp_avg_sq, opt_r.exp_avg_sq, strict=True):
        np.testing.assert_allclose(m_k.numpy(), m_r.numpy(), rtol=1e-3, atol=1e-9)


def test_sampling_kernel_matches_torch():
    """Inverse-CDF sampling: the compiled actors give the torch reference's actions and
    log-probabilities (and never an action outside an agent's table)."""
    model = ActorCritic(8, (5, 10) * 3, (16, 16), "relu", torch.Generator().manual_seed(5))
    g = torch.Generator().manual_seed(6)
    obs = 3 * torch.randn(6, 700, 8, generator=g)
    uniform = torch.rand(6, 700, generator=g)
    actions, logp = model.sample(obs, uniform)
    ref_actions, ref_logp = model.sample_reference(obs, uniform)
    assert (actions != ref_actions).float().mean() < 1e-3  # a draw on a cdf step may round apart
    same = actions == ref_actions
    np.testing.assert_allclose(logp[same].numpy(), ref_logp[same].numpy(), rtol=1e-5, atol=1e-5)
    assert actions[0::2].max() <= 4 and actions[1::2].max() <= 9
    assert len(set(actions[0].tolist())) == 5  # all of the leader's actions occur


def test_smallest_picks_what_a_stable_sort_picks():
    """The minibatch pick: the same indices, in the same order, as a stable argsort's first
    ``size``, with ties (coarse draws) and without, and when every entry is taken."""
    from auvpaper.rl.kernels import smallest

    g = np.random.default_rng(3)
    for levels, size, m in ((None, 128, 512), (7, 128, 512), (3, 5, 40), (None, 40, 40)):
        for _ in range(20):
            draws = g.random(m).astype(np.float32)
            if levels:
                draws = np.floor(draws * levels).astype(np.float32)
            expected = np.argsort(draws, kind="mergesort")[:size]
            np.testing.assert_array_equal(smallest(draws, size), expected)


def test_compiled_forward_passes_match_torch():
    """The critics' values and the discriminators' logits computed in the kernels agree with
    the torch networks, for every agent or a range of them."""
    model = ActorCritic(8, (5, 10) * 2, (16, 16), "relu", torch.Generator().manual_seed(2))
    g = torch.Generator().manual_seed(3)
    obs = torch.randn(4, 300, 8, generator=g)
    with torch.no_grad():
        reference = model.forward(obs)[1]
    np.testing.assert_allclose(model.value(obs).numpy(), reference.numpy(), rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(model.value(obs[2:], slice(2, 4)).numpy(), reference[2:].numpy(),
                               rtol=1e-5, atol=1e-5)
    disc = Discriminators(8, (5, 10) * 2, (16, 16), generator=torch.Generator().manual_seed(4))
    actions = torch.randint(0, 5, (4, 300), generator=g)
    with torch.no_grad():
        reference = disc(obs, actions)
    np.testing.assert_allclose(disc.logits(obs, actions).numpy(), reference.numpy(),
                               rtol=1e-5, atol=1e-5)
