"""The one PPO implementation (paper Eq. 13), used by the experts, the IPPO baseline and MAGAIL.

Advantages by GAE over a rollout of T steps of N episodes for A agents; a time-limit truncation
bootstraps from the critic's value of the final observation, a termination (failure or goal)
does not. The update is the clipped surrogate + c1 value loss - c2 entropy, on minibatches drawn
per agent, with Adam; gradients are clipped per network.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from auvpaper.config import PPOSettings
from auvpaper.rl.networks import ActorCritic


def gae(rewards, values, next_values, terminated, ended, gamma: float, lam: float) -> np.ndarray:
    """Generalised advantage estimates, all arrays (T, ...) in time order.

    ``next_values[t]`` is V of the observation after step t: the next state, or the final
    observation of an episode that ended at t. ``terminated[t]``: no value after t (failure or
    goal). ``ended[t]``: the episode ended at t (terminated or truncated), so the estimate does
    not run into the next episode. Steps after the rollout bootstrap from ``next_values[T-1]``.
    """
    rewards = np.asarray(rewards, dtype=np.float64)
    adv = np.zeros_like(rewards)
    running = np.zeros_like(rewards[0])
    for t in range(rewards.shape[0] - 1, -1, -1):
        delta = rewards[t] + gamma * (1.0 - terminated[t]) * next_values[t] - values[t]
        running = delta + gamma * lam * (1.0 - ended[t]) * running
        adv[t] = running
    return adv


@dataclass
class Batch:
    """One rollout, flattened per agent: tensors (A, M, ...)."""

    obs: torch.Tensor
    actions: torch.Tensor
    logp: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor


def make_optimizer(model: ActorCritic, settings: PPOSettings) -> torch.optim.Adam:
    """Adam over both agents' parameters (element-wise, so the same as one Adam per agent);
    the fused kernel is ~15 % faster per update here."""
    return torch.optim.Adam(model.parameters(), lr=settings.learning_rate, eps=settings.adam_eps,
                            fused=True)


def _clip_per_network(model: ActorCritic, max_norm: float) -> torch.Tensor:
    """Scale each network's gradient (every agent's actor and critic on its own) to norm
    <= max_norm. Parameters are stacked (actors..., critics...) along the first axis.

    Clipping the actor and the critic apart keeps the critic's large early gradients (returns
    of ~200) from shrinking the actor's step.
    """
    grads = [p.grad for p in model.parameters() if p.grad is not None]
    norm = torch.stack([g.pow(2).reshape(g.shape[0], -1).sum(1) for g in grads]).sum(0).sqrt()
    scale = (max_norm / (norm + 1e-6)).clamp(max=1.0)  # (2A,)
    for g in grads:
        g.mul_(scale.reshape(-1, *([1] * (g.dim() - 1))))
    return norm


def update(model: ActorCritic, optimizer: torch.optim.Optimizer, batch: Batch,
           settings: PPOSettings, num_updates: int, generator: torch.Generator) -> dict:
    """``num_updates`` minibatch steps of Eq. 13 on ``batch``; returns mean diagnostics."""
    a, m = batch.actions.shape
    size = min(settings.minibatch_size, m)
    rows = torch.arange(a).unsqueeze(1)
    stats = torch.zeros(6)
    for _ in range(num_updates):
        idx = torch.rand(a, m, generator=generator).argsort(dim=1)[:, :size]  # (A, size)
        obs = batch.obs[rows, idx]
        act = batch.actions[rows, idx]
        adv = batch.advantages[rows, idx]
        ret = batch.returns[rows, idx]
        old = batch.logp[rows, idx]
        if settings.normalize_advantages:
            adv = (adv - adv.mean(1, keepdim=True)) / (adv.std(1, keepdim=True) + 1e-8)
        logp_all, value = model(obs)
        logp = logp_all.gather(-1, act.unsqueeze(-1)).squeeze(-1)
        ratio = (logp - old).exp()
        surrogate = torch.min(ratio * adv, ratio.clamp(1 - settings.clip, 1 + settings.clip) * adv)
        policy_loss = -surrogate.mean(1)  # (A,)
        value_loss = 0.5 * (value - ret).pow(2).mean(1)
        entropy = -(logp_all.exp() * logp_all).sum(-1).mean(1)
        loss = (policy_loss + settings.value_coef * value_loss
                - settings.entropy_coef * entropy).sum()  # agents are independent terms
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        grad_norm = _clip_per_network(model, settings.max_grad_norm)
        optimizer.step()
        with torch.no_grad():
            clipped = ((ratio - 1).abs() > settings.clip).float().mean()
            approx_kl = ((ratio - 1) - (logp - old)).mean()
            stats += torch.stack([policy_loss.mean(), value_loss.mean(), entropy.mean(),
                                  clipped, approx_kl, grad_norm.mean()]).detach()
    stats /= max(num_updates, 1)
    keys = ("policy_loss", "value_loss", "entropy", "clip_fraction", "approx_kl", "grad_norm")
    return dict(zip(keys, stats.tolist(), strict=True))
