"""MAGAIL's per-AUV discriminators (paper §3.2, Algorithm 1; SPEC §7 and E3).

D_i(o, a) is the probability that a pair (normalised observation, one-hot action) comes from the
expert. Each AUV of the formation has its own discriminator; they are separate networks evaluated
in one batched call. They are
trained with Adam on binary cross-entropy (expert 1, policy 0), and the policy's reward is

    r = -log(1 - D) = softplus(logit)        (Eq. 11 with E3's labels)

which is finite for every logit and increasing in D. It is never negative, so every step alive
pays whatever D says (Kostrikov et al. 2019 on this survival bias when episodes end early);
``magail.reward_form`` offers the other two forms of SPEC §13, each increasing in D and computed
from the logit s: negative log D = -softplus(-s) (<= 0: ending early pays) and logit
log D - log(1 - D) = s (sign-neutral, AIRL's form).

The update of a rollout, for K runs stacked like their policies (``auvpaper.rl.ppo``'s layout):
run j's discriminators make ``num_updates[j]`` Adam steps, each on ``batch_size`` expert pairs and
``batch_size`` of the rollout's policy pairs drawn with run j's generator. On the CPU the steps
run in one compiled call (``kernels.discriminator_update``); elsewhere, and with
``training.matmul: bf16`` (its products under autocast), in ``update_autograd``, the reference
the kernel is tested against.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from auvpaper.data.demos import DemoFileError, Demonstrations
from auvpaper.env.equations import normalise
from auvpaper.rl import kernels
from auvpaper.rl.networks import BatchedMLP, active_rows
from auvpaper.rl.optim import StackedAdam

STAT_NAMES = ("loss", "accuracy_expert", "accuracy_policy")


REWARD_FORMS = {  # config magail.reward_form -> the reward as a function of D's logit s
    "positive": F.softplus,                  # -log(1 - D) >= 0, the paper's Eq. 11
    "negative": lambda s: -F.softplus(-s),   # log D <= 0
    "logit": lambda s: s,                    # log D - log(1 - D)
}


def gail_reward(logits: torch.Tensor, form: str = "positive",
                epsilon: float = 0.0) -> torch.Tensor:
    """The policy's reward of each pair from its discriminator logit, in a stable form (finite
    for every logit): ``form`` of ``REWARD_FORMS``, D first clipped to [epsilon, 1 - epsilon]
    (as the logit to +-log((1 - epsilon) / epsilon)) when epsilon > 0."""
    if epsilon > 0:
        bound = math.log((1.0 - epsilon) / epsilon)
        logits = logits.clamp(-bound, bound)
    return REWARD_FORMS[form](logits)


class Discriminators(nn.Module):
    """One discriminator per agent on (obs, one-hot action): obs (A, B, o), actions (A, B) ->
    logits (A, B)."""

    def __init__(self, obs_size: int, num_actions: tuple[int, ...], hidden: tuple[int, ...],
                 activation: str = "relu", generator: torch.Generator | None = None) -> None:
        super().__init__()
        self.num_actions = tuple(num_actions)
        self.width = max(num_actions)
        self.net = BatchedMLP([obs_size + self.width, *hidden, 1], activation,
                              out_gains=[1.0] * len(num_actions), generator=generator)

    def forward(self, obs: torch.Tensor, actions: torch.Tensor,
                rows: torch.Tensor | None = None) -> torch.Tensor:
        """Logits (A, B); with ``rows``, only those discriminators (obs (len(rows), B, o))."""
        onehot = F.one_hot(actions, self.width).to(obs.dtype)
        return self.net(torch.cat([obs, onehot], dim=-1), rows).squeeze(-1)

    @torch.no_grad()
    def logits(self, obs: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """``forward`` without gradients; on the CPU in one compiled call
        (``kernels.discriminator_logits``)."""
        if obs.device.type != "cpu":
            return self(obs, actions)
        out = np.empty(actions.shape, dtype=np.float32)
        kernels.discriminator_logits(*self.net.layer_arrays(), np.ascontiguousarray(obs.numpy()),
                                     np.ascontiguousarray(actions.numpy()), self.width,
                                     self.net.activation_code, out)
        return torch.from_numpy(out)

    def loss(self, expert_obs, expert_actions, policy_obs, policy_actions, rows=None):
        """Binary cross-entropy per agent (expert labelled 1, policy 0) and the accuracies."""
        b = expert_obs.shape[1]  # both halves through the networks in one batched call
        logits = self(torch.cat([expert_obs, policy_obs], 1),
                      torch.cat([expert_actions, policy_actions], 1), rows)
        le, lp = logits[:, :b], logits[:, b:]
        loss = (F.binary_cross_entropy_with_logits(le, torch.ones_like(le), reduction="none")
                .mean(1)
                + F.binary_cross_entropy_with_logits(lp, torch.zeros_like(lp), reduction="none")
                .mean(1))
        with torch.no_grad():
            acc_expert = (le > 0).float().mean(1)
            acc_policy = (lp < 0).float().mean(1)
        return loss, acc_expert, acc_policy


class ExpertSampler:
    """Draws expert pairs for the discriminator batches, per agent (the demonstrations' agents,
    whose rows of ``obs_scale`` normalise them).

    ``balanced`` (the paper's method, §3.2): equal numbers from the pairs where an obstacle is
    detected (some sector < range) and from those where none is, for each agent on its own;
    ``uniform``: original MAGAIL.
    """

    def __init__(self, demos: Demonstrations, obs_scale: np.ndarray, mode: str,
                 generator: torch.Generator) -> None:
        if mode not in ("balanced", "uniform"):
            raise ValueError(f"expert sampling must be 'balanced' or 'uniform', got {mode!r}")
        self.mode = mode
        self.generator = generator
        self.obs, self.actions, self.groups = [], [], []
        if len(demos.agents) != len(obs_scale):
            raise DemoFileError(f"{demos.path}: demonstrations of {len(demos.agents)} agents "
                                f"{demos.agents}, but the formation has {len(obs_scale)}")
        for k, agent in enumerate(demos.agents):
            obs = torch.as_tensor(normalise(demos.obs[agent], obs_scale[k]), dtype=torch.float32)
            self.obs.append(obs)
            self.actions.append(torch.as_tensor(demos.actions[agent]))
            detected = torch.as_tensor(demos.obstacle_detected[agent])
            groups = (torch.nonzero(detected).squeeze(1), torch.nonzero(~detected).squeeze(1))
            if mode == "balanced":
                for name, g in zip(("obstacle-detected", "no-obstacle"), groups, strict=True):
                    if len(g) == 0:
                        raise DemoFileError(
                            f"{demos.path}: the {agent}'s demonstrations have no {name} pairs, "
                            "so balanced expert sampling is impossible (use uniform)")
            self.groups.append(groups)

    def sample(self, size: int, flags: bool = True, steps: int | None = None):
        """(A, size, obs) observations, (A, size) actions and, with ``flags``, (A, size)
        obstacle flags; with ``steps``, that many batches at once, (A, steps, size, ...), in
        one draw per group (training does without the flags: they cost ~4 % of a MAGAIL run)."""
        shape = (size,) if steps is None else (steps, size)
        obs, actions, detected = [], [], []
        for k in range(len(self.obs)):
            if self.mode == "uniform":
                idx = torch.randint(len(self.obs[k]), shape, generator=self.generator)
            else:
                half = size // 2
                parts = []
                for g, count in zip(self.groups[k], (half, size - half), strict=True):
                    parts.append(g[torch.randint(len(g), (*shape[:-1], count),
                                                 generator=self.generator)])
                idx = torch.cat(parts, dim=-1)
            obs.append(self.obs[k][idx])
            actions.append(self.actions[k][idx])
            if flags:
                detected.append(torch.isin(idx, self.groups[k][0]))
        if not flags:
            return torch.stack(obs), torch.stack(actions)
        return torch.stack(obs), torch.stack(actions), torch.stack(detected)


@dataclass
class Minibatches:
    """Every discriminator step's pairs of one rollout, per (run, agent) row; U = max steps."""

    policy_idx: torch.Tensor  # (K*A, U, b) indices of policy pairs into the rollout
    expert_obs: torch.Tensor  # (K*A, U, b, obs) normalised expert observations
    expert_actions: torch.Tensor  # (K*A, U, b)


def minibatch_pairs(generators: list[torch.Generator], samplers: list[ExpertSampler],
                    num_updates: list[int], agents: int, pairs: int, obs_size: int,
                    batch_size: int) -> Minibatches:
    """The pairs of every step, drawn per run: run j's ``num_updates[j]`` steps' policy pairs,
    then its expert pairs, each in one draw from its own generator and sampler; the rest
    stay 0."""
    runs, u_max = len(num_updates), max(num_updates, default=0)
    idx = torch.zeros(runs * agents, u_max, batch_size, dtype=torch.int64)
    e_obs = torch.zeros(runs * agents, u_max, batch_size, obs_size)
    e_act = torch.zeros(runs * agents, u_max, batch_size, dtype=torch.int64)
    for j, n in enumerate(num_updates):
        if n == 0:
            continue
        rows = slice(j * agents, (j + 1) * agents)
        idx[rows, :n] = torch.randint(pairs, (agents, n, batch_size), generator=generators[j])
        e_obs[rows, :n], e_act[rows, :n] = samplers[j].sample(batch_size, False, steps=n)
    return Minibatches(idx, e_obs, e_act)


def update(disc: Discriminators, optimizer: StackedAdam, obs: torch.Tensor,
           actions: torch.Tensor, num_updates: list[int], generators: list[torch.Generator],
           samplers: list[ExpertSampler], batch_size: int, matmul: str = "fp32") -> torch.Tensor:
    """The discriminator steps of one rollout (policy pairs ``obs`` (K*A, M, obs), ``actions``
    (K*A, M)) for K runs at once, their products in ``matmul`` precision (``fp32``, or ``bf16``
    under autocast: ``auvpaper.rl.precision``). Returns (K*A, len(STAT_NAMES)), each the mean
    over that run's steps (NaN for a run that made none)."""
    ka, m = actions.shape
    agents = ka // len(num_updates)
    batches = minibatch_pairs(generators, samplers, num_updates, agents, m, obs.shape[2],
                              batch_size)
    if matmul == "bf16" or obs.device.type != "cpu":
        return update_autograd(disc, optimizer, obs, actions, num_updates, batches, matmul)
    sums = np.zeros((ka, len(STAT_NAMES)))
    data = kernels.DiscriminatorData(
        batches.policy_idx.numpy(), np.ascontiguousarray(obs.numpy()),
        np.ascontiguousarray(actions.numpy()), batches.expert_obs.numpy(),
        batches.expert_actions.numpy())
    kernels.discriminator_update(optimizer.kernel_state(disc.net, num_updates), data,
                                 disc.width, disc.net.activation_code, sums)
    optimizer.advance(num_updates)
    return _means(torch.from_numpy(sums).float(), num_updates, agents)


def update_autograd(disc: Discriminators, optimizer: StackedAdam, obs: torch.Tensor,
                    actions: torch.Tensor, num_updates: list[int], batches: Minibatches,
                    matmul: str = "fp32") -> torch.Tensor:
    """``update`` with torch autograd (any device), on the pairs ``batches`` holds; with
    ``matmul`` bf16, each step's forward pass under autocast (fp32 weights, loss and Adam)."""
    ka = actions.shape[0]
    agents = ka // len(num_updates)
    sums = torch.zeros(ka, len(STAT_NAMES))
    for u in range(max(num_updates, default=0)):
        on = active_rows(num_updates, u, agents)
        rows = on.rows.unsqueeze(1)
        idx = batches.policy_idx[on.rows, u]
        # one autocast per step: autocast caches its bf16 copies of the weights until it ends,
        # and Adam changes the weights in place after each step
        with torch.autocast(obs.device.type, dtype=torch.bfloat16, enabled=matmul == "bf16"):
            loss, acc_e, acc_p = disc.loss(batches.expert_obs[on.rows, u],
                                           batches.expert_actions[on.rows, u],
                                           obs[rows, idx], actions[rows, idx], on.select)
        optimizer.zero_grad()
        loss.sum().backward()
        optimizer.step(on.runs)
        sums[on.rows] += torch.stack([loss.detach(), acc_e, acc_p], dim=1)
    return _means(sums, num_updates, agents)


def _means(sums: torch.Tensor, num_updates: list[int], agents: int) -> torch.Tensor:
    """Sums over each row's steps -> means (0/0 = NaN where a run made no step)."""
    counts = torch.tensor(num_updates, dtype=torch.float32).repeat_interleave(agents)
    return sums / counts.unsqueeze(1)
