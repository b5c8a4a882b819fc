"""Adam for K independent runs whose networks are stacked on the leading axis.

Adam is element-wise, so one optimiser over the stacked parameters is K optimisers, provided each
run keeps its own step count (bias correction) and learning rate, and a run that takes no step
this time is masked: its parameters and moments stay exactly as they were.
"""

from __future__ import annotations

import math

import torch

from auvpaper.rl.networks import run_rows


class StackedAdam:
    """Adam (Kingma & Ba; torch.optim.Adam's update) over parameters laid out (block, run, agent)
    on their leading axis, with per-run step counts, learning rates and a per-step run mask."""

    def __init__(self, params, runs: int, lr: float, betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8, agents: int = 2) -> None:
        self.params = [p for p in params if p.requires_grad]
        self.runs, self.agents = runs, agents
        self.betas, self.eps = betas, eps
        self.lr = [float(lr)] * runs  # per run; annealing sets these
        self.steps = [0] * runs
        self.exp_avg = [torch.zeros_like(p) for p in self.params]
        self.exp_avg_sq = [torch.zeros_like(p) for p in self.params]
        # run index of every leading row, per distinct leading size
        self._run_of: dict[int, torch.Tensor] = {}
        for p in self.params:
            n = p.shape[0]
            if n not in self._run_of:
                run_of = torch.empty(n, dtype=torch.long)
                for j in range(runs):
                    run_of[run_rows(n, runs, j, agents)] = j
                self._run_of[n] = run_of

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self, active: list[bool] | None = None) -> None:
        """One Adam step for every run with ``active[j]`` (default: all)."""
        active = [True] * self.runs if active is None else list(active)
        b1, b2 = self.betas
        for j in range(self.runs):
            if active[j]:
                self.steps[j] += 1
        # per-run scalars in float64, as torch.optim.Adam computes them for one run
        step_size = [self.lr[j] / (1 - b1 ** max(self.steps[j], 1)) for j in range(self.runs)]
        bc2_sqrt = [math.sqrt(1 - b2 ** max(self.steps[j], 1)) for j in range(self.runs)]
        mask_all = all(active)
        for p, m, v in zip(self.params, self.exp_avg, self.exp_avg_sq, strict=True):
            g = p.grad if p.grad is not None else torch.zeros_like(p)
            run_of = self._run_of[p.shape[0]]
            shape = (-1,) + (1,) * (p.dim() - 1)
            size = torch.tensor(step_size, dtype=p.dtype)[run_of].reshape(shape)
            bc2 = torch.tensor(bc2_sqrt, dtype=p.dtype)[run_of].reshape(shape)
            m_new = m * b1 + g * (1 - b1)
            v_new = v * b2 + g * g * (1 - b2)
            p_new = p - size * (m_new / (v_new.sqrt() / bc2 + self.eps))
            if mask_all:
                m.copy_(m_new), v.copy_(v_new), p.copy_(p_new)
            else:
                keep = torch.tensor(active)[run_of].reshape(shape)
                m.copy_(torch.where(keep, m_new, m))
                v.copy_(torch.where(keep, v_new, v))
                p.copy_(torch.where(keep, p_new, p))

    # ------------------------------------------------------------------ one run's slice

    def run_state(self, run: int) -> dict:
        """Run ``run``'s moments and step count (for its resume file)."""
        rows = [run_rows(p.shape[0], self.runs, run, self.agents) for p in self.params]
        return {"step": self.steps[run], "lr": self.lr[run],
                "exp_avg": [m[r].clone() for m, r in zip(self.exp_avg, rows, strict=True)],
                "exp_avg_sq": [v[r].clone() for v, r in zip(self.exp_avg_sq, rows, strict=True)]}

    def load_run_state(self, run: int, state: dict) -> None:
        self.steps[run] = int(state["step"])
        self.lr[run] = float(state["lr"])
        for k, p in enumerate(self.params):
            rows = run_rows(p.shape[0], self.runs, run, self.agents)
            self.exp_avg[k][rows] = state["exp_avg"][k]
            self.exp_avg_sq[k][rows] = state["exp_avg_sq"][k]
