"""Training runs of a named method (config key ``methods``): one seed, or a group of seeds in
one process (``auvpaper.rl.train.train_group``), each run with its own outputs."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from auvpaper.config import Config, ConfigError, MethodConfig, is_plugin, kind_of
from auvpaper.data.demos import load_demos
from auvpaper.pipeline.study import demos_path, expert_of, run_dir, run_seed, study_input
from auvpaper.rl.bc import train_bc
from auvpaper.rl.magail import MagailHook
from auvpaper.rl.methods import Trainee, run_plugin
from auvpaper.rl.policy import load_policy
from auvpaper.rl.train import RunSpec, train_group


def method_spec(config: Config, method: str) -> MethodConfig:
    methods = config.methods
    if method not in methods:
        raise ConfigError(f"unknown method {method!r} (config key methods); known: "
                          f"{', '.join(methods)}")
    return methods[method]


def run_group(config: Config, method: str, seeds: list[int], out_dirs: list[str | Path],
              demos_paths: list[str | Path | None] | None = None, threads: int = 1,
              init_paths: list[str | Path] | None = None) -> list[pd.DataFrame]:
    """Train ``method`` with every seed of ``seeds`` (run j's outputs in ``out_dirs[j]``, its
    demonstrations, for MAGAIL and BC, in ``demos_paths[j]``; with ``methods.{method}.init``,
    its actors start from the policy in ``init_paths[j]``)."""
    m = method_spec(config, method)
    demos_paths = demos_paths or [None] * len(seeds)
    if len(demos_paths) != len(seeds) or len(out_dirs) != len(seeds):
        raise ValueError(f"{len(seeds)} seeds need as many output folders and demonstration "
                         f"files, got {len(out_dirs)} and {len(demos_paths)}")
    kind = kind_of(m.kind)
    if (kind.imitation or m.demos) and any(p is None for p in demos_paths):
        raise ConfigError(f"method {method!r} (kind {m.kind}) needs demonstrations")
    if is_plugin(m.kind):
        demos = tuple(load_demos(p) for p in demos_paths) if m.demos else None
        return run_plugin(Trainee(config, method, m, tuple(seeds),
                                  tuple(Path(d) for d in out_dirs), demos, threads))
    if kind.trainer == "bc":  # supervised and cheap: the seeds one after the other
        return [train_bc(config, load_demos(p), s, d, run=method, threads=threads)
                for s, d, p in zip(seeds, out_dirs, demos_paths, strict=True)]
    runs = config.runs
    specs = [RunSpec(run=method, seed=s, ppo=config.ppo[m.ppo],
                     episodes=runs.episodes, checkpoint_every=runs.checkpoint_every,
                     task=config.training.task, critic=kind.critic)
             for s in seeds]
    initial = None
    if m.init is not None:
        if init_paths is None or len(init_paths) != len(seeds):
            raise ConfigError(f"method {method!r} starts from {m.init!r} (config key "
                              f"methods.{method}.init): pass one policy per seed")
        initial = [load_policy(config, p).state_dict() for p in init_paths]
    hook = None
    if kind.imitation:  # a PPO kind that imitates: MAGAIL's discriminators give its rewards
        hook = MagailHook(config, [load_demos(p) for p in demos_paths], m.sampling,
                          list(seeds), config.training.num_envs)
    return train_group(config, specs, out_dirs, threads=threads, hook=hook, initial=initial)


def train_outputs(config: Config, method: str, curves: list, demos: list,
                  threads: int = 1, inits: list | None = None) -> dict[int, pd.DataFrame]:
    """Train the runs of ``method`` whose curve.csv files a job writes (rules
    train_{method}_seeds*): each seed read from its run folder, its demonstrations its own
    expert replicate's file (``auvpaper.pipeline.study.expert_of``) found among the inputs
    ``demos``. Returns each seed's learning curve."""
    out_dirs = [Path(c).parent for c in curves]
    seeds = [run_seed(d) for d in out_dirs]
    selection = method_spec(config, method).demos
    paths = None
    if selection:
        paths = [study_input(demos, demos_path(expert_of(s, config.experts.seeds), selection))
                 for s in seeds]
    init = method_spec(config, method).init
    init_paths = None
    if init:
        init_paths = [study_input(inits or [], f"{run_dir(init, s)}/final.pt") for s in seeds]
    frames = run_group(config, method, seeds, out_dirs, paths, threads=threads,
                       init_paths=init_paths)
    return dict(zip(seeds, frames, strict=True))
