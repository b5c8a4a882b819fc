"""Per-AUV networks, evaluated for every AUV of the formation in one batched call.

Each AUV has its own actor (categorical policy over its action table) and its own critic, both on
its own local observation only (decentralised training and execution, paper §3.1). The AUVs'
parameters are stored stacked along a leading "agent" axis and applied with batched matrix
products, so one call serves all of them; no parameter or gradient is shared between the agents.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import torch
from torch import nn

from auvpaper.config import Config
from auvpaper.rl import kernels

ACTIVATIONS = {"relu": torch.relu_, "tanh": torch.tanh_}  # in place on a fresh product
MASKED_LOGIT = -1e9  # logits of actions an agent does not have (the leader has 5 of 10)


def resolve_device(name: str) -> torch.device:
    """``auto``: CUDA when available, else CPU."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


class BatchedMLP(nn.Module):
    """``n`` independent MLPs with the same layer sizes: (n, B, in) -> (n, B, out).

    Orthogonal initialisation (hidden gain sqrt 2, output gain ``out_gains[i]`` for model i),
    zero biases (CleanRL's PPO details).
    """

    def __init__(self, sizes: list[int], activation: str, out_gains: list[float],
                 generator: torch.Generator | None = None) -> None:
        super().__init__()
        n = len(out_gains)
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for k, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
            last = k == len(sizes) - 2
            w = torch.empty(n, fan_in, fan_out)
            for i in range(n):
                nn.init.orthogonal_(w[i].T, gain=out_gains[i] if last else math.sqrt(2.0),
                                    generator=generator)
            self.weights.append(nn.Parameter(w))
            self.biases.append(nn.Parameter(torch.zeros(n, 1, fan_out)))
        self.activation = ACTIVATIONS[activation]
        self.activation_name = activation
        self.activation_code = kernels.ACTIVATION_CODES[activation]  # for the compiled kernels

    def layer_arrays(self) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
        """NumPy views (sharing memory, CPU) of the stacked weights and biases, as the compiled
        kernels (``auvpaper.rl.kernels``) take them. Kept while the parameters' storage is the
        same (updates and ``load_state_dict`` write in place): an evaluation asks every step."""
        storage = tuple(p.data_ptr() for p in (*self.weights._parameters.values(),
                                               *self.biases._parameters.values()))
        cached = self.__dict__.get("_layer_arrays")
        if cached is None or cached[0] != storage:
            cached = (storage, (tuple(w.detach().numpy() for w in self.weights),
                                tuple(b.detach().numpy() for b in self.biases)))
            self.__dict__["_layer_arrays"] = cached
        return cached[1]

    def forward(self, x: torch.Tensor, rows: torch.Tensor | slice | None = None) -> torch.Tensor:
        """(n, B, in) -> (n, B, out); with ``rows`` (indices or a slice), only those models:
        (len(rows), B, in) -> (len(rows), B, out), gradients flowing back into those rows."""
        last = len(self.weights) - 1
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            if isinstance(rows, slice):  # a range of models: views, no copy
                w, b = w[rows], b[rows]
            elif rows is not None:
                w, b = w.index_select(0, rows), b.index_select(0, rows)
            x = torch.baddbmm(b, x, w)
            if k < last:
                x = self.activation(x)
        return x

    def forward_t(self, x: torch.Tensor, rows: torch.Tensor | slice | None = None
                  ) -> torch.Tensor:
        """The same as ``forward`` but the output transposed: (n, B, in) -> (n, out, B). Small
        outputs (the 10 logits) then lie along the batch, where softmax-like reductions over
        them vectorise (log_softmax over a last axis of 10 is ~10x slower here)."""
        # the product in the usual layout, then one small copy: a transposed product would hand
        # the hidden layers a transposed (strided) gradient, and ReLU's backward on strided
        # memory costs more than all the matrix products here
        return self.forward(x, rows).transpose(1, 2).contiguous()


def _log_softmax_t(logits_t: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Log-probabilities (A, width, B) from transposed actor outputs and the logit mask
    (A, 1, width) that gives an agent's missing actions ~ -1e9."""
    return torch.log_softmax(logits_t + mask.transpose(1, 2), dim=1)


class ActorCritic(nn.Module):
    """Actors and critics of the A AUVs (agent 0 the leader, then the followers).

    The 2A networks (A actors, then A critics; same hidden sizes) run as one batched MLP whose
    output is as wide as the largest action table; a critic uses its first output. With
    ``actor_inputs`` < ``obs_size`` (MAPPO's centralised critics: ``joint_observations``) the
    actors see only the first ``actor_inputs`` entries of their input (the agent's own
    observation) and the critics all of it.
    """

    def __init__(self, obs_size: int, num_actions: tuple[int, ...], hidden: tuple[int, ...],
                 activation: str, generator: torch.Generator | None = None,
                 actor_inputs: int | None = None) -> None:
        super().__init__()
        n = len(num_actions)
        width = max(num_actions)
        self.num_agents = n
        self.num_actions = tuple(num_actions)
        self.actor_inputs = obs_size if actor_inputs is None else actor_inputs
        self.nets = BatchedMLP([obs_size, *hidden, width], activation,
                               out_gains=[0.01] * n + [1.0] * n, generator=generator)
        self.register_buffer("last_action", torch.tensor(num_actions).reshape(n, 1) - 1,
                             persistent=False)
        self.actor_rows = slice(0, n)  # the actors' networks (the critics follow)
        mask = torch.zeros(n, 1, width)
        for i, k in enumerate(num_actions):
            mask[i, 0, k:] = MASKED_LOGIT
        self.register_buffer("logit_mask", mask)

    @classmethod
    def from_config(cls, config: Config, obs_size: int, num_actions: tuple[int, ...],
                    generator: torch.Generator | None = None, actor_inputs: int | None = None):
        return cls(obs_size, num_actions, config.networks.hidden, config.networks.activation,
                   generator, actor_inputs)

    def forward_t(self, obs: torch.Tensor, agents: torch.Tensor | None = None
                  ) -> tuple[torch.Tensor, torch.Tensor]:
        """Log-probabilities transposed, (A, width, B), and values (A, B) for observations
        (A, B, obs): the layout the PPO update and sampling use (see ``BatchedMLP.forward_t``).
        With ``agents`` (indices into the A agents), only those agents' networks run: obs is
        then (len(agents), B, obs); the PPO update skips runs that make no step this way."""
        n = self.num_agents
        rows = None if agents is None else torch.cat([agents, agents + n])
        mask = self.logit_mask if agents is None else self.logit_mask.index_select(0, agents)
        k = obs.shape[0]
        inputs = obs.repeat(2, 1, 1)
        if self.actor_inputs < obs.shape[2]:  # the actors' copy: their own observation only
            inputs[:k, :, self.actor_inputs:] = 0.0
        out = self.nets.forward_t(inputs, rows)
        return _log_softmax_t(out[:k], mask), out[k:, 0, :]

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Log-probabilities (A, B, width) and values (A, B) for observations (A, B, obs)."""
        logp, value = self.forward_t(obs)
        return logp.transpose(1, 2), value

    def log_probs(self, obs: torch.Tensor) -> torch.Tensor:
        """(A, B, width) log-probabilities; actions an agent lacks get ~ -1e9. The actors only
        (acting and behaviour cloning need no values): half the work of ``forward``, the same
        numbers."""
        out = self.nets.forward_t(obs, self.actor_rows)
        return _log_softmax_t(out, self.logit_mask).transpose(1, 2)

    def value(self, obs: torch.Tensor, agents: slice | None = None) -> torch.Tensor:
        """(A, B) state values: the critics only; with ``agents`` (a range of the A agents),
        only theirs (obs (len(agents), B, obs)). On the CPU in one compiled call
        (``kernels.critic_values``; torch's batched products are ~2x slower for these shapes)."""
        n = self.num_agents
        first = n + (0 if agents is None else agents.start)
        if obs.device.type != "cpu":
            return self.nets.forward(obs, slice(first, first + obs.shape[0]))[:, :, 0]
        out = np.empty(obs.shape[:2], dtype=np.float32)
        kernels.critic_values(*self.nets.layer_arrays(), first,
                              np.ascontiguousarray(obs.numpy()), self.nets.activation_code, out)
        return torch.from_numpy(out)

    @torch.no_grad()
    def act(self, obs: torch.Tensor, greedy: bool = False, generator=None,
            uniform: torch.Tensor | None = None):
        """Actions (A, B) and their log-probabilities (A, B) for observations (A, B, obs):
        the arg-max, or sampled (``sample``) from ``uniform`` draws (A, B), by default drawn
        from ``generator``."""
        if greedy:
            logp = self.log_probs(obs)
            actions = logp.argmax(dim=-1)
            return actions, logp.gather(-1, actions.unsqueeze(-1)).squeeze(-1)
        if uniform is None:
            uniform = torch.rand(obs.shape[:2], generator=generator)
        return self.sample(obs, uniform.to(obs.device))

    @torch.no_grad()
    def sample(self, obs: torch.Tensor, uniform: torch.Tensor):
        """Actions (A, B) by inverse CDF from ``uniform`` draws (A, B) in [0, 1), and their
        log-probabilities: each agent's draw is its own, so a run's actions do not depend on
        which other runs share the batch (torch.multinomial takes one generator per call).
        On the CPU in one compiled call (``kernels.sample_actions``: the actors only)."""
        if obs.device.type == "cpu":
            a, b = uniform.shape
            actions = np.empty((a, b), dtype=np.int64)
            logp = np.empty((a, b), dtype=np.float32)
            kernels.sample_actions(
                *self.nets.layer_arrays(),
                np.ascontiguousarray(obs.numpy()), np.ascontiguousarray(uniform.numpy()),
                self.logit_mask[:, 0, :].numpy(), self.last_action[:, 0].numpy(),
                self.nets.activation_code, actions, logp)
            return torch.from_numpy(actions), torch.from_numpy(logp)
        return self.sample_reference(obs, uniform)

    @torch.no_grad()
    def sample_reference(self, obs: torch.Tensor, uniform: torch.Tensor):
        """``sample`` in torch operations (any device; the kernel is tested against it)."""
        logp = self.forward_t(obs)[0]  # (A, width, B)
        cdf = logp.exp().cumsum(1)
        actions = (cdf <= uniform.unsqueeze(1)).sum(1)
        actions = torch.minimum(actions, self.last_action)  # rounding: cdf[-1] may be < 1
        return actions, logp.gather(1, actions.unsqueeze(1)).squeeze(1)



def joint_observations(obs: np.ndarray) -> np.ndarray:
    """(..., A, q) local observations -> (..., A, A*q) MAPPO critic inputs: agent a's row is
    its own observation, then the others' in agent order (so its first q entries are what its
    actor sees)."""
    agents = obs.shape[-2]
    order = [[a, *(b for b in range(agents) if b != a)] for a in range(agents)]
    return obs[..., order, :].reshape(*obs.shape[:-2], agents, agents * obs.shape[-1])


def with_actors(state: dict, source: dict, agents: int) -> dict:
    """``state`` (one run of ``agents`` agents) with its actors' parameters taken from
    ``source``'s (a policy of the same networks): a run that starts from another method's
    policy (config ``methods.{name}.init``) keeps its own freshly drawn critics."""
    out = {k: v.clone() for k, v in state.items()}
    for key, value in out.items():
        if key.startswith("nets."):
            value[:agents] = source[key][:agents]
    return out


def centralised_state(state: dict, agents: int, joint_size: int,
                      generator: torch.Generator | None = None) -> dict:
    """A MAPPO run's state dict (input ``joint_size`` = A*q) from a freshly initialised or
    cloned decentralised one (input q): the actors' first layers padded with zero rows (their
    own observation's weights kept), the critics' first layers drawn anew over the joint input
    (orthogonal, gain sqrt 2, as ``BatchedMLP``)."""
    out = dict(state)
    w = state["nets.weights.0"]
    wide = w.new_zeros((w.shape[0], joint_size, w.shape[2]))
    wide[:agents, : w.shape[1]] = w[:agents]
    for i in range(agents, w.shape[0]):
        nn.init.orthogonal_(wide[i].T, gain=math.sqrt(2.0), generator=generator)
    out["nets.weights.0"] = wide
    return out


def decentralised_state(state: dict, agents: int, obs_size: int) -> dict:
    """The executable policy of a MAPPO state dict: every network's first layer cut to the
    agent's own observation (exact for the actors, whose other weights are zero; the critics'
    cut is no value function: the trained critics stay in the centralised state)."""
    out = dict(state)
    out["nets.weights.0"] = state["nets.weights.0"][:, :obs_size].contiguous()
    return out


class ActiveRows(NamedTuple):
    """The runs that make one minibatch step and their rows of a stacked network."""

    runs: list[bool]  # per run: it makes this step
    select: torch.Tensor | None  # the active (run, agent) rows; None when every run is active
    rows: torch.Tensor  # the active rows as indices (every row when every run is active)


def active_rows(num_updates: list[int], step: int, agents: int) -> ActiveRows:
    """Who makes minibatch step ``step`` when run j makes ``num_updates[j]`` steps: a run past
    its count is not computed at all (no forward pass, no gradient, no optimiser step)."""
    runs = [step < n for n in num_updates]
    on = [j for j, active in enumerate(runs) if active]
    select = None if len(on) == len(runs) else torch.tensor(
        [j * agents + a for j in on for a in range(agents)])
    rows = torch.arange(len(runs) * agents) if select is None else select
    return ActiveRows(runs, select, rows)
