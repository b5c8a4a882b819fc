"""Behaviour cloning: each AUV's actor (every agent of the formation) fitted by cross-entropy to
its expert's actions.

The simplest imitation baseline the paper names. After every epoch the policy is rolled out for
``bc.eval_episodes`` episodes; those evaluation-reward returns form its learning curve, in the
same format as the RL runs (one row per episode).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from auvpaper import __version__
from auvpaper.config import Config
from auvpaper.data.demos import DemoFileError, Demonstrations
from auvpaper.env.equations import normalise, observation_scale
from auvpaper.io import write_csv
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.policy import build_policy, policy_meta
from auvpaper.rl.rollout import rollout
from auvpaper.rl.train import curve_columns

EVAL_SEED_STRIDE = 1000  # epoch e of seed s is evaluated on rollout seed 1000 s + e: distinct for
# fewer than 1000 epochs, and apart from other seeds' evaluation episodes


def fit_epoch(model: ActorCritic, optimizer, obs: torch.Tensor, actions: torch.Tensor,
              batch: int, generator: torch.Generator) -> float:
    """One pass over the pairs (A, M, o) / (A, M) in shuffled minibatches; mean loss."""
    a, m = actions.shape
    order = torch.randperm(m, generator=generator)
    rows = torch.arange(a).unsqueeze(1)
    total = 0.0
    for start in range(0, m, batch):
        idx = order[start:start + batch].unsqueeze(0).expand(a, -1)
        logp = model.log_probs(obs[rows, idx])
        loss = -logp.gather(-1, actions[rows, idx].unsqueeze(-1)).mean(dim=(1, 2)).sum()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        total += loss.item() * idx.shape[1]
    return total / m


def accuracy(model: ActorCritic, obs: torch.Tensor, actions: torch.Tensor) -> np.ndarray:
    with torch.no_grad():
        return (model.log_probs(obs).argmax(-1) == actions).float().mean(1).numpy()


def demo_tensors(config: Config, demos: Demonstrations) -> tuple[torch.Tensor, torch.Tensor]:
    """Normalised observations (A, M, o) and actions (A, M) of the config's agents."""
    if demos.agents != config.agents:
        raise DemoFileError(f"{demos.path} demonstrates agents {demos.agents}, but the config's "
                            f"formation has {config.agents} (config key formation)")
    scale = observation_scale(config)
    obs = torch.stack([torch.as_tensor(normalise(demos.obs[a], scale[k]), dtype=torch.float32)
                       for k, a in enumerate(config.agents)])
    actions = torch.stack([torch.as_tensor(demos.actions[a]) for a in config.agents])
    return obs, actions


def train_bc(config: Config, demos: Demonstrations, seed: int, out_dir: str | Path,
             run: str = "bc", threads: int = 1) -> pd.DataFrame:
    """Fit, evaluate after each epoch, write ``curve.csv`` and ``final.pt``; return the curve."""
    torch.set_num_threads(threads)
    torch.manual_seed(seed)
    b = config.bc
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    obs, actions = demo_tensors(config, demos)
    model = build_policy(config)
    # the critics get no gradient from the cross-entropy, so Adam leaves them as initialised
    optimizer = torch.optim.Adam(model.parameters(), lr=b.learning_rate)
    generator = torch.Generator().manual_seed(seed)
    rows, start, env_steps = [], time.perf_counter(), 0
    for epoch in range(b.epochs):
        fit_epoch(model, optimizer, obs, actions, b.minibatch_size, generator)
        episodes = rollout(config, model, b.eval_episodes, EVAL_SEED_STRIDE * seed + epoch,
                           greedy=False)
        for e in episodes:
            env_steps += e.length
            rows.append([run, seed, len(rows) + 1, env_steps, time.perf_counter() - start,
                         *e.returns, e.length, e.success])
    frame = pd.DataFrame(rows, columns=curve_columns(config.agents))
    meta = {"run": run, "seed": seed, "episodes": len(frame), "package_version": __version__,
            "config_sha256": config.sha256(),
            "train_accuracy": accuracy(model, obs, actions).tolist(),
            "policy": policy_meta(config)}
    ckpt.save(out_dir / "final.pt", {"meta": meta, "model": model.state_dict()})
    write_csv(frame, out_dir / "curve.csv")
    return frame
