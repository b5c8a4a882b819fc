"""Adam for K independent runs whose networks are stacked on the leading axis.

Adam is element-wise, so one optimiser over the stacked parameters is K optimisers, provided each
run keeps its own step count (bias correction) and learning rate, and a run that takes no step
this time is masked: its parameters and moments stay exactly as they were.

On the CPU the compiled updates (``auvpaper.rl.kernels``) take the moments as NumPy views
(``kernel_state``) and do the Adam arithmetic themselves, then count their steps here (``advance``);
``step`` (torch's fused Adam) serves the autograd reference updates on any device.
"""

from __future__ import annotations

import numpy as np
import torch
from torch.optim.adam import adam

from auvpaper.rl.kernels import AdamState
from auvpaper.rl.stacking import run_rows, run_slices


class StackedAdam:
    """Adam over parameters laid out (block, run, agent) on their leading axis, with per-run step
    counts, learning rates and a per-step run mask.

    Each run's rows are a few contiguous slices of every parameter, so a step is torch's fused
    Adam kernel on the active runs' slices (views), each slice with its run's step count: the
    arithmetic of ``torch.optim.Adam(fused=True)`` for each run on its own.
    """

    def __init__(self, params, runs: int, lr: float, betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8, *, agents: int) -> None:
        self.params = [p for p in params if p.requires_grad]
        self.runs, self.agents = runs, agents
        self.betas, self.eps = tuple(betas), eps
        self.lr = [float(lr)] * runs  # per run; annealing sets these
        self.exp_avg = [torch.zeros_like(p) for p in self.params]
        self.exp_avg_sq = [torch.zeros_like(p) for p in self.params]
        self._slices = [[run_slices(p.shape[0], runs, j, agents) for p in self.params]
                        for j in range(runs)]
        self._state_views = [(self._views(j, [p.data for p in self.params]),
                              self._views(j, self.exp_avg), self._views(j, self.exp_avg_sq))
                             for j in range(runs)]
        # one step-count tensor per (run, slice): the fused kernel reads one per tensor
        self._step_tensors = [[torch.zeros((), dtype=torch.float32)
                               for chunks in self._slices[j] for _ in chunks]
                              for j in range(runs)]

    @property
    def steps(self) -> list[int]:
        return [int(t[0].item()) if t else 0 for t in self._step_tensors]

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    def _views(self, run: int, tensors: list[torch.Tensor]) -> list[torch.Tensor]:
        return [t[c] for t, chunks in zip(tensors, self._slices[run], strict=True)
                for c in chunks]

    @torch.no_grad()
    def step(self, active: list[bool] | None = None) -> None:
        """One Adam step for every run with ``active[j]`` (default: all); the others' parameters,
        moments and step counts are left exactly as they are."""
        active = [True] * self.runs if active is None else list(active)
        grads = [p.grad if p.grad is not None else torch.zeros_like(p) for p in self.params]
        by_lr: dict[float, list[int]] = {}
        for j in range(self.runs):
            if active[j]:
                by_lr.setdefault(self.lr[j], []).append(j)
        for lr, runs in by_lr.items():
            lists = ([], [], [], [], [])
            for j in runs:
                params, exp_avg, exp_avg_sq = self._state_views[j]
                lists[0].extend(params)
                lists[1].extend(self._views(j, grads))
                lists[2].extend(exp_avg)
                lists[3].extend(exp_avg_sq)
                lists[4].extend(self._step_tensors[j])
            adam(lists[0], lists[1], lists[2], lists[3], [], lists[4], fused=True,
                 amsgrad=False, beta1=self.betas[0], beta2=self.betas[1], lr=lr,
                 weight_decay=0.0, eps=self.eps, maximize=False)

    # ------------------------------------------------------- the compiled kernels' view

    def kernel_state(self, mlp, counts: list[int]) -> AdamState:
        """What a compiled update (``auvpaper.rl.kernels``) takes for a ``BatchedMLP`` whose
        parameters this optimiser holds: its weights and biases and their moments (NumPy views,
        updated in place), then per row (run, agent) the step count so far, the learning rate
        and the number of steps to take (``counts`` per run), and Adam's constants."""
        index = {id(p): k for k, p in enumerate(self.params)}

        def moments(m: list[torch.Tensor], group) -> tuple[np.ndarray, ...]:
            return tuple(m[index[id(p)]].numpy() for p in group)

        def per_row(values, dtype) -> np.ndarray:
            return np.repeat(np.asarray(values, dtype=dtype), self.agents)

        return AdamState(*mlp.layer_arrays(), moments(self.exp_avg, mlp.weights),
                         moments(self.exp_avg_sq, mlp.weights), moments(self.exp_avg, mlp.biases),
                         moments(self.exp_avg_sq, mlp.biases), per_row(self.steps, np.float64),
                         per_row(self.lr, np.float64), per_row(counts, np.int64),
                         self.betas[0], self.betas[1], self.eps)

    def advance(self, counts: list[int]) -> None:
        """Count ``counts[j]`` steps that run j's parameters took outside ``step``."""
        for tensors, n in zip(self._step_tensors, counts, strict=True):
            for t in tensors:
                t.add_(float(n))

    # ------------------------------------------------------------------ one run's slice

    def run_state(self, run: int) -> dict:
        """Run ``run``'s moments, step count and learning rate (for its resume file)."""
        rows = [run_rows(p.shape[0], self.runs, run, self.agents) for p in self.params]
        return {"step": self.steps[run], "lr": self.lr[run],
                "exp_avg": [m[r].clone() for m, r in zip(self.exp_avg, rows, strict=True)],
                "exp_avg_sq": [v[r].clone() for v, r in zip(self.exp_avg_sq, rows, strict=True)]}

    def load_run_state(self, run: int, state: dict) -> None:
        for t in self._step_tensors[run]:
            t.fill_(float(state["step"]))
        self.lr[run] = float(state["lr"])
        for k, p in enumerate(self.params):
            rows = run_rows(p.shape[0], self.runs, run, self.agents)
            self.exp_avg[k][rows] = state["exp_avg"][k]
            self.exp_avg_sq[k][rows] = state["exp_avg_sq"][k]
