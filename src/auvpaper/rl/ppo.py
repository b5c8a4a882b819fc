"""The one PPO implementation (paper Eq. 13), used by the experts, the IPPO baseline and MAGAIL.

Advantages by GAE over a rollout of T steps of N episodes for A agents; a time-limit truncation
bootstraps from the critic's value of the final observation, a termination (failure or goal)
does not. The update is the clipped surrogate + c1 value loss - c2 entropy, on minibatches drawn
per agent, with Adam; gradients are clipped per network. Everything is written for K independent
runs stacked on the leading axis (K = 1 for a run on its own).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from auvpaper.config import PPOSettings
from auvpaper.rl import kernels
from auvpaper.rl.networks import ActorCritic, active_rows
from auvpaper.rl.optim import StackedAdam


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


STAT_NAMES = ("policy_loss", "value_loss", "entropy", "clip_fraction", "approx_kl",
              "actor_grad_norm", "critic_grad_norm")


def make_optimizer(model: ActorCritic, settings: PPOSettings, runs: int = 1) -> StackedAdam:
    """Adam over the stacked actor-critics of ``runs`` runs (element-wise: one Adam per run and
    agent, each with its own step count and learning rate)."""
    return StackedAdam(model.parameters(), runs, settings.learning_rate, eps=settings.adam_eps,
                       agents=model.num_agents // runs)


def _clip_per_network(model: ActorCritic, max_norm: float) -> torch.Tensor:
    """Scale each network's gradient (every agent's actor and critic on its own) to norm
    <= max_norm; return the norms before clipping, (networks,) laid out (actors..., critics...).

    Clipping the actor and the critic apart keeps the critic's large early gradients (returns
    of ~200) from shrinking the actor's step.
    """
    grads = [p.grad for p in model.parameters() if p.grad is not None]
    square = grads[0].pow(2).reshape(grads[0].shape[0], -1).sum(1)
    for g in grads[1:]:  # added one by one: a reduction over a stacked axis may change its
        square = square + g.pow(2).reshape(g.shape[0], -1).sum(1)  # order with the batch shape
    norm = square.sqrt()
    scale = (max_norm / (norm + 1e-6)).clamp(max=1.0)
    for g in grads:
        g.mul_(scale.reshape(-1, *([1] * (g.dim() - 1))))
    return norm


def minibatch_draws(generators: list[torch.Generator], num_updates: list[int], agents: int,
                    pairs: int) -> torch.Tensor:
    """(K*A, max steps, M) uniform draws that pick the minibatches: run j's rows get
    ``num_updates[j]`` steps' worth from its own generator (the rest stay 0, unused). Step u of
    a row takes the pairs at its ``minibatch_size`` smallest draws (a stable sort: ties, likely
    among 512 float32 draws, in a fixed order)."""
    runs = len(num_updates)
    draws = torch.zeros(runs * agents, max(num_updates, default=0), pairs)
    for j, (g, n) in enumerate(zip(generators, num_updates, strict=True)):
        if n:
            draws[j * agents:(j + 1) * agents, :n] = torch.rand(
                n, agents, pairs, generator=g).transpose(0, 1)
    return draws


def update(model: ActorCritic, optimizer: StackedAdam, batch: Batch, settings: PPOSettings,
           num_updates: list[int], generators: list[torch.Generator]) -> torch.Tensor:
    """Minibatch steps of Eq. 13 for K runs at once: run j makes ``num_updates[j]`` steps, each
    on ``minibatch_size`` pairs per agent drawn with its own ``generators[j]``; a run past its
    count is masked (no gradient, no optimiser step). Returns (K*A, len(STAT_NAMES)) diagnostics,
    each the mean over that run's steps (NaN for a run that made none).

    On the CPU the steps run in one compiled call (``kernels.ppo_update``; ~3x faster per step
    here at K = 1-2);
    elsewhere in ``update_autograd``, the reference the kernel is tested against.
    """
    ka, m = batch.actions.shape
    draws = minibatch_draws(generators, num_updates, ka // len(num_updates), m)
    if batch.obs.device.type != "cpu":
        return update_autograd(model, optimizer, batch, settings, num_updates, draws)
    agents = ka // len(num_updates)
    stats = np.zeros((ka, len(STAT_NAMES)))
    data = kernels.PPOData(draws.numpy(), *(np.ascontiguousarray(t.numpy()) for t in (
        batch.obs, batch.actions, batch.logp, batch.advantages, batch.returns,
        model.logit_mask[:, 0, :])))
    params = kernels.PPOParams(
        min(settings.minibatch_size, m), settings.clip, settings.value_coef,
        settings.entropy_coef, settings.max_grad_norm, settings.normalize_advantages,
        model.nets.activation_code, model.actor_inputs)
    kernels.ppo_update(optimizer.kernel_state(model.nets, num_updates), data, params, stats)
    optimizer.advance(num_updates)
    counts = torch.tensor(num_updates, dtype=torch.float64).repeat_interleave(agents)
    return (torch.from_numpy(stats) / counts.unsqueeze(1)).float()  # 0/0 = NaN: no step


def update_autograd(model: ActorCritic, optimizer: StackedAdam, batch: Batch,
                    settings: PPOSettings, num_updates: list[int],
                    draws: torch.Tensor) -> torch.Tensor:
    """``update`` with torch autograd (any device), on the minibatches ``draws`` picks."""
    ka, m = batch.actions.shape
    runs = len(num_updates)
    agents = ka // runs
    size = min(settings.minibatch_size, m)
    stats = torch.zeros(ka, len(STAT_NAMES))
    for u in range(max(num_updates, default=0)):
        on = active_rows(num_updates, u, agents)
        rows = on.rows.unsqueeze(1)
        idx = draws[on.rows, u].argsort(dim=1, stable=True)[:, :size].to(batch.obs.device)
        obs = batch.obs[rows, idx]
        act = batch.actions[rows, idx]
        adv = batch.advantages[rows, idx]
        ret = batch.returns[rows, idx]
        old = batch.logp[rows, idx]
        if settings.normalize_advantages:
            adv = (adv - adv.mean(1, keepdim=True)) / (adv.std(1, keepdim=True) + 1e-8)
        logp_all, value = model.forward_t(obs, on.select)  # (rows, width, size), (rows, size)
        logp = logp_all.gather(1, act.unsqueeze(1)).squeeze(1)
        ratio = (logp - old).exp()
        surrogate = torch.min(ratio * adv, ratio.clamp(1 - settings.clip, 1 + settings.clip) * adv)
        policy_loss = -surrogate.mean(1)  # (rows,)
        value_loss = 0.5 * (value - ret).pow(2).mean(1)
        entropy = -(logp_all.exp() * logp_all).sum(1).mean(1)
        loss = policy_loss + settings.value_coef * value_loss - settings.entropy_coef * entropy
        optimizer.zero_grad()
        loss.sum().backward()  # runs and agents are independent terms
        grad_norm = _clip_per_network(model, settings.max_grad_norm)
        optimizer.step(on.runs)
        with torch.no_grad():
            clipped = ((ratio - 1).abs() > settings.clip).float().mean(1)
            approx_kl = ((ratio - 1) - (logp - old)).mean(1)
            step = torch.stack([policy_loss, value_loss, entropy, clipped, approx_kl,
                                grad_norm[on.rows], grad_norm[ka + on.rows]], dim=1)
            stats[on.rows] += step.detach()
    counts = torch.tensor(num_updates, dtype=torch.float32).repeat_interleave(agents)
    return stats / counts.unsqueeze(1)  # 0/0 = NaN where a run made no step
