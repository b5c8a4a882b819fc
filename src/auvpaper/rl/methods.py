"""Method kinds: the built-in trainers and plug-ins, and the run-folder contract every trainer
writes (docs/methods.md).

A method's ``kind`` (config ``methods.{name}.kind``) is a built-in (``BUILTIN_KINDS``: ``ippo``,
``mappo``, ``magail``, ``bc``) or a plug-in: ``package.module:function`` (importable) or
``path/to/file.py:function`` (relative to the working directory, the pipeline's root). A plug-in
trainer is called as

    trainer(Trainee) -> list[pandas.DataFrame]      # one learning curve per seed

and writes, in each seed's run folder, what evaluation, Fig 8, Table 3, the scores and the
claims read: ``final.pt`` (``write_run``: the final policy, an actor-critic of the config's
networks) and ``curve.csv`` (one row per training episode, ``auvpaper.rl.train
.curve_columns``). ``check_run`` refuses a folder that lacks either, naming the method.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import torch

from auvpaper import __version__
from auvpaper.config import Config, ConfigError, MethodConfig
from auvpaper.data.demos import Demonstrations
from auvpaper.io import write_csv
from auvpaper.kinds import plugin_module
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.policy import load_policy, policy_meta
from auvpaper.rl.train import curve_columns


class RunContractError(RuntimeError):
    """A trainer finished without writing what its runs must hold."""


@dataclass(frozen=True)
class Trainee:
    """What a trainer gets: the typed config, the method's name and spec (``spec.options``: its
    own settings), the seeds of its group with their run folders, and, if the spec names
    ``demos``, each seed's demonstrations (its expert replicate's file)."""

    config: Config
    method: str
    spec: MethodConfig
    seeds: tuple[int, ...]
    out_dirs: tuple[Path, ...]
    demos: tuple[Demonstrations, ...] | None
    threads: int = 1


def resolve_plugin(kind: str, where: str) -> Callable[[Trainee], list[pd.DataFrame]]:
    """The trainer a plug-in kind names; errors name the config key ``where``."""
    module, name = plugin_module(kind, where)
    trainer = getattr(module, name, None)
    if not callable(trainer):
        target = kind.rpartition(":")[0]
        raise ConfigError(f"{where}: {target!r} has no function {name!r}")
    return trainer


def write_run(config: Config, out_dir: str | Path, model: ActorCritic, curve: pd.DataFrame,
              run: str, seed: int, **meta) -> None:
    """The run-folder contract a plug-in writes: ``final.pt`` (``model``, which evaluation
    loads like any run's) and ``curve.csv``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    info = {"run": run, "seed": seed, "episodes": len(curve), "package_version": __version__,
            "config_sha256": config.sha256(), "policy": policy_meta(config), **meta}
    ckpt.save(out_dir / "final.pt", {"meta": info, "model": model.state_dict()})
    write_csv(curve, out_dir / "curve.csv")


def check_run(config: Config, method: str, out_dir: str | Path) -> None:
    """Refuse a run folder without a loadable final policy or a learning curve of the
    contract's columns, naming the method and the file."""
    out_dir = Path(out_dir)
    final, curve = out_dir / "final.pt", out_dir / "curve.csv"
    for path in (final, curve):
        if not path.is_file():
            raise RunContractError(f"method {method!r} wrote no {path} (a trainer must write "
                                   "final.pt and curve.csv in each run folder: docs/methods.md)")
    try:
        load_policy(config, final)
    except Exception as exc:  # noqa: BLE001 (any failure to load is the trainer's to fix)
        raise RunContractError(f"method {method!r}: {final} is not a policy of this config's "
                               f"networks: {exc}") from None
    columns = list(pd.read_csv(curve, nrows=1).columns)
    missing = [c for c in curve_columns(config.agents) if c not in columns]
    if missing:
        raise RunContractError(f"method {method!r}: {curve} lacks columns {missing}")


def run_plugin(trainee: Trainee) -> list[pd.DataFrame]:
    """Call a plug-in trainer and check each of its run folders."""
    torch.set_num_threads(trainee.threads)
    where = f"methods.{trainee.method}.kind"
    curves = resolve_plugin(trainee.spec.kind, where)(trainee)
    if not isinstance(curves, Sequence) or len(curves) != len(trainee.seeds):
        raise RunContractError(f"method {trainee.method!r}: its trainer returned {curves!r}, "
                               f"not one learning curve per seed ({len(trainee.seeds)})")
    for d in trainee.out_dirs:
        check_run(trainee.config, trainee.method, d)
    return list(curves)
