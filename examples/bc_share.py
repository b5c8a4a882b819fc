"""An example method plug-in (docs/methods.md): behaviour cloning from the first ``share`` of
each agent's demonstration pairs, to ask how much data BC needs. Declared in ``methods:``

    bc_quarter: {kind: "examples/bc_share.py:train", demos: optimal,
                 options: {share: 0.25, epochs: 5, learning_rate: 1.0e-3, minibatch_size: 256}}

it trains on the same experts, seeds and demonstrations as the built-in methods, and its runs
are evaluated, tabulated and scored like theirs. ``KIND`` registers it as the built-in kinds
are registered (auvpaper.kinds): what a method of it must set, and its jobs' priority.
"""

import time

import pandas as pd
import torch

from auvpaper.kinds import Kind
from auvpaper.rl.bc import demo_tensors, fit_epoch
from auvpaper.rl.methods import Trainee, write_run
from auvpaper.rl.policy import build_policy
from auvpaper.rl.rollout import rollout
from auvpaper.rl.train import curve_columns

KIND = Kind("bc_share", "plugin", needs=("demos",), imitation=True, priority=1)
EVAL_EPISODES = 2  # rolled out after each epoch: the learning curve


def train(t: Trainee) -> list[pd.DataFrame]:
    """One run per seed: fit, roll out after each epoch, write final.pt and curve.csv."""
    opts = t.spec.options or {}
    share, epochs = float(opts.get("share", 0.25)), int(opts.get("epochs", 5))
    lr, batch = float(opts.get("learning_rate", 1e-3)), int(opts.get("minibatch_size", 256))
    curves = []
    for seed, out_dir, demos in zip(t.seeds, t.out_dirs, t.demos, strict=True):
        torch.manual_seed(seed)
        obs, actions = demo_tensors(t.config, demos)
        keep = max(1, int(share * actions.shape[1]))
        obs, actions = obs[:, :keep], actions[:, :keep]
        model = build_policy(t.config)
        optimizer = torch.optim.Adam(model.parameters(), lr=lr)
        generator = torch.Generator().manual_seed(seed)
        rows, steps, start = [], 0, time.perf_counter()
        for epoch in range(epochs):
            fit_epoch(model, optimizer, obs, actions, batch, generator)
            for e in rollout(t.config, model, EVAL_EPISODES, 10_000 * seed + epoch, greedy=False):
                steps += e.length
                rows.append([t.method, seed, len(rows) + 1, steps, time.perf_counter() - start,
                             *e.returns, e.length, e.success])
        curve = pd.DataFrame(rows, columns=curve_columns(t.config.agents))
        write_run(t.config, out_dir, model, curve, t.method, seed, pairs=keep)
        curves.append(curve)
    return curves
