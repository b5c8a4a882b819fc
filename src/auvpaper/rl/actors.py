"""A trained policy's actors as NumPy arrays: what the jobs that only play episodes hold. They
sample with the compiled kernel that ``ActorCritic.sample`` calls on the CPU, so their actions
are the same bit for bit, and they never load torch (its import is ~1.5 s of CPU per job; a
greedy rollout alone builds the torch network, on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from auvpaper.rl import kernels

if TYPE_CHECKING:
    from auvpaper.rl.networks import ActorCritic


class Actors:
    """The actors of A agents (of every stacked run: agent rows (run, agent)) from an
    ActorCritic state dict of arrays or CPU tensors (``nets.weights.{k}``, ``nets.biases.{k}``:
    actors then critics; ``logit_mask`` (A, 1, width): 0 for an agent's actions, -1e9 past)."""

    def __init__(self, state: dict[str, np.ndarray], activation: str,
                 model: ActorCritic | None = None) -> None:
        state = {k: np.asarray(v) for k, v in state.items()}  # tensors (on the CPU): views
        layers = sum(k.startswith("nets.weights.") for k in state)
        self.state = state
        self.ws = tuple(state[f"nets.weights.{k}"] for k in range(layers))
        self.bs = tuple(state[f"nets.biases.{k}"] for k in range(layers))
        self.mask = np.ascontiguousarray(state["logit_mask"][:, 0, :])
        self.last_action = (self.mask == 0).sum(axis=1).astype(np.int64) - 1
        self.activation = activation
        self._model = model  # the torch network of greedy actions, built on first use

    @classmethod
    def of(cls, model: ActorCritic) -> Actors:
        """The actors of a torch ActorCritic (on the CPU, views of its parameters): a learner's
        rollouts (BC's learning curve) sample as the jobs that play episodes do."""
        state = {k: v.detach().cpu().numpy() for k, v in model.state_dict().items()}
        return cls(state, model.nets.activation_name, model)

    @property
    def num_agents(self) -> int:
        return self.mask.shape[0]

    def state_dict(self) -> dict[str, np.ndarray]:
        return self.state

    def act(self, obs: np.ndarray, greedy: bool, uniform: np.ndarray) -> np.ndarray:
        """Actions (A, B) for observations (A, B, obs), float32 and C-contiguous: sampled by
        inverse CDF from ``uniform`` (A, B) (``kernels.sample_actions``), or the arg-max."""
        if greedy:
            return self._greedy(obs)
        actions = np.empty(uniform.shape, dtype=np.int64)
        logp = np.empty(uniform.shape, dtype=np.float32)
        kernels.sample_actions(self.ws, self.bs, obs, uniform, self.mask, self.last_action,
                               kernels.ACTIVATION_CODES[self.activation], actions, logp)
        return actions

    def _greedy(self, obs: np.ndarray) -> np.ndarray:
        """``ActorCritic.act(greedy=True)``: the arg-max of the torch network's log-probabilities
        (one obvious place for them; a greedy evaluation is a study of its own, not the
        default)."""
        import torch

        if self._model is None:
            from auvpaper.rl.networks import ActorCritic

            model = ActorCritic(self.ws[0].shape[1], tuple(int(k) + 1 for k in self.last_action),
                                tuple(w.shape[2] for w in self.ws[:-1]), self.activation)
            model.load_state_dict({k: torch.from_numpy(v) for k, v in self.state.items()})
            self._model = model
        device = self._model.logit_mask.device
        actions, _ = self._model.act(torch.from_numpy(obs).to(device), greedy=True)
        return actions.cpu().numpy()
