"""One training run of a named method (config key ``methods``) and seed."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from auvpaper.config import Config, ConfigError, MethodConfig
from auvpaper.data.demos import load_demos
from auvpaper.rl.bc import train_bc
from auvpaper.rl.magail import MagailHook
from auvpaper.rl.train import RunSpec, train


def method_spec(config: Config, method: str) -> MethodConfig:
    methods = config.methods
    if method not in methods:
        raise ConfigError(f"unknown method {method!r} (config key methods); known: "
                          f"{', '.join(methods)}")
    return methods[method]


def run_method(config: Config, method: str, seed: int, out_dir: str | Path,
               demos_path: str | Path | None = None, threads: int = 1) -> pd.DataFrame:
    """Train ``method`` with ``seed``; outputs in ``out_dir`` (curve.csv, final.pt, ...)."""
    m = method_spec(config, method)
    runs = config.runs
    if m.kind == "bc":
        return train_bc(config, load_demos(demos_path), seed, out_dir, run=method,
                        threads=threads)
    spec = RunSpec(run=method, seed=seed, ppo=config.ppo[m.ppo],
                   episodes=runs.episodes, checkpoint_every=runs.checkpoint_every)
    hook = None
    if m.kind == "magail":
        hook = MagailHook(config, load_demos(demos_path), m.sampling, seed,
                          config.training.num_envs)
    return train(config, spec, out_dir, threads=threads, hook=hook)
