"""The compiled updates (auvpaper.rl.kernels) against their torch-autograd references."""

import copy

import numpy as np
import pytest
import torch

from auvpaper.config import PPOSettings
from auvpaper.rl import ppo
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


def test_discriminator_kernel_matches_autograd():
    """The MAGAIL hook's compiled and autograd discriminator steps give the same networks."""
    from auvpaper.rl.magail import MagailHook
    from auvpaper.rl.train import Rollout

    class _Hook(MagailHook):  # the two update paths without a config or demonstrations
        def __init__(self, seed):
            self.settings = type("S", (), {"batch_size": 32, "updates_per_episode": 3})()
            self.runs, self.obs_size = RUNS, 8
            self.generators = [torch.Generator().manual_seed(seed + j) for j in range(RUNS)]
            self.disc = Discriminators(8, (5, 10) * RUNS, (16, 16),
                                       generator=torch.Generator().manual_seed(9))
            self.opt = StackedAdam(self.disc.parameters(), RUNS, 1e-3, eps=1e-8)

            class _Sampler:
                def __init__(s, g):
                    s.g = g

                def sample(s, size, flags=False):
                    return (torch.randn(AGENTS, size, 8, generator=s.g),
                            torch.randint(0, 5, (AGENTS, size), generator=s.g))
            self.samplers = [_Sampler(g) for g in self.generators]

    kernel, reference = _Hook(0), _Hook(0)
    g = torch.Generator().manual_seed(4)
    rollout = Rollout(torch.randn(RUNS * AGENTS, 64, 8, generator=g),
                      torch.randint(0, 5, (RUNS * AGENTS, 64), generator=g),
                      torch.zeros(RUNS * AGENTS, 64), np.zeros((4, RUNS * 16)), [2, 1],
                      [True, True], 4, 16)
    for counts in ([6, 3], [0, 4]):
        before = {k: v.clone() for k, v in kernel.disc.state_dict().items()}
        batches_k = kernel._batches(counts, 64, AGENTS)
        batches_r = reference._batches(counts, 64, AGENTS)
        for a, b in zip(batches_k, batches_r, strict=True):
            assert torch.equal(a, b)
        stats_k = kernel._update_compiled(rollout, counts, batches_k, AGENTS)
        stats_r = reference._update_autograd(rollout, counts, batches_r, AGENTS)
        np.testing.assert_allclose(stats_k.numpy(), stats_r.numpy(), rtol=1e-4, atol=1e-5)
        for key, value in kernel.disc.state_dict().items():
            np.testing.assert_allclose(value.numpy(), reference.disc.state_dict()[key].numpy(),
                                       rtol=1e-4, atol=2e-6, err_msg=key)
            if counts[0] == 0:  # run 0's rows 0, 1 untouched
                assert torch.equal(value[:2], before[key][:2]), key
    assert kernel.opt.steps == reference.opt.steps == [6, 7]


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
