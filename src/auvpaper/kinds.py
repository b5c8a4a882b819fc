"""The method kinds (config ``methods.{name}.kind``), each declared once: how it trains, what a
method of it must set, whether it learns from demonstrations, its critics, the tables a run
writes and its jobs' priority. The schema's checks, the workflow's rules (train.smk), the
trainers' dispatch (``auvpaper.rl.runs``) and the jobs' split (``auvpaper.pipeline.jobs``)
derive from ``KINDS``; a kind that is not one of them is a plug-in (``module:function``,
``auvpaper.rl.methods``), which gets ``plugin_kind``'s defaults.

What a kind's training jobs read of the config stays data, in resources/reads.yaml (entry
``train_run:{kind}``; a test checks there is one per kind and none other): an edit there reruns
the jobs whose reads change, where an edit of this module, code every rule imports, reruns all.

Adding a built-in kind: its entry here, its reads entry and its trainer
(``auvpaper.rl.runs.run_group``). A plug-in registers the same way: its module declares
``KIND = Kind(...)`` beside its trainer (examples/bc_share.py), which ``kind_of`` reads from the
module's source without importing it.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from dataclasses import dataclass, replace
from functools import cache
from pathlib import Path
from types import ModuleType


@dataclass(frozen=True)
class Kind:
    name: str
    trainer: str  # "ppo" (auvpaper.rl.train), "bc" (auvpaper.rl.bc), "plugin" (rl.methods)
    needs: tuple[str, ...] = ()  # keys a method of this kind must set (the schema's check)
    imitation: bool = False  # learns from its expert replicate's demonstrations
    critic: str | None = None  # a PPO kind's critics: "local" or "centralised" (MAPPO's)
    tables: tuple[str, ...] = ()  # per-run tables beside curve.csv and final.pt
    priority: int = 1  # its training jobs' scheduling priority (longest first)
    roles: tuple[str, ...] = ()  # the config roles (auvpaper.config.Roles) a method of it may play

    @property
    def ppo(self) -> bool:
        """Trained by PPO: snapshots every ``checkpoint_every`` episodes, may start from another
        method's policy (``methods.{name}.init``)."""
        return self.trainer == "ppo"


# Priorities: the longest jobs first once they can start (below the experts' 10, above the
# evaluations' 0); without them the scheduler ran evaluations while the last MAGAIL job waited.
KINDS = {k.name: k for k in (
    Kind("ippo", "ppo", needs=("ppo",), critic="local", tables=("diagnostics",), priority=2,
         roles=("baseline", "strong_baseline")),
    Kind("mappo", "ppo", needs=("ppo",), critic="centralised", tables=("diagnostics",),
         priority=2),
    Kind("magail", "ppo", needs=("ppo", "demos", "sampling"), imitation=True, critic="local",
         tables=("diagnostics", "discriminator"), priority=3,
         roles=("imitation_optimal", "imitation_suboptimal", "ablation")),
    Kind("bc", "bc", needs=("demos",), imitation=True, roles=("cloning",)),
)}
EXPERT_KIND = "ippo"  # the kind the experts train with (config experts.ppo)
BUILTIN_KINDS = tuple(KINDS)  # the package's own trainers
PPO_KINDS = tuple(name for name, k in KINDS.items() if k.ppo)
IMITATION_KINDS = tuple(name for name, k in KINDS.items() if k.imitation)


def is_plugin(kind: str) -> bool:
    """A method kind that names a trainer outside the package (auvpaper.rl.methods)."""
    return kind not in KINDS


def role_kinds(role: str) -> tuple[str, ...]:
    """The built-in kinds whose methods may play config role ``role``."""
    return tuple(name for name, k in KINDS.items() if role in k.roles)


def plugin_module(kind: str, where: str) -> tuple[ModuleType, str]:
    """The module a plug-in kind (``module:function`` or ``file.py:function``, relative to the
    working directory) names, imported once, and the function's name; errors name ``where``."""
    from auvpaper.config_sections import ConfigError  # the config's error type, no cycle

    target, _, name = kind.rpartition(":")
    if not target or not name:
        raise ConfigError(f"{where}: {kind!r} is neither a built-in kind {BUILTIN_KINDS} nor "
                          "'module:function' or 'file.py:function'")
    try:
        if target.endswith(".py"):  # the file as it is now, wherever the working directory is
            path = Path(target).resolve()
            if not path.is_file():
                raise FileNotFoundError(target)
            return _import(str(path), path.stat().st_mtime_ns), name
        return _import(target), name
    except ImportError as exc:
        raise ConfigError(f"{where}: cannot import plug-in {target!r}: {exc}") from None
    except FileNotFoundError:
        raise ConfigError(f"{where}: plug-in file {target!r} does not exist") from None


@cache
def _import(target: str, version: int = 0) -> ModuleType:
    """A module by import path, or a file by its absolute path (``version``: its mtime)."""
    if not target.endswith(".py"):
        return importlib.import_module(target)
    path = Path(target)
    spec = importlib.util.spec_from_file_location(f"auvpaper_plugin_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def plugin_kind(kind: str) -> Kind:
    """A plug-in's entry: the ``KIND`` its module declares (named as the config names it), or,
    when it declares none or its file cannot be found yet (training says why), the defaults: it
    asks for what it needs itself (its method's ``demos`` makes it learn from demonstrations)
    and writes no tables."""
    declared = _declared(kind)
    return Kind(kind, "plugin") if declared is None else replace(declared, name=kind,
                                                                 trainer="plugin")


def _declared(kind: str) -> Kind | None:
    """The module's ``KIND = Kind(...)``, read from its source without importing it (a config
    is checked in processes that must not import the trainer's torch): a call with literal
    arguments; None when the module has no ``KIND`` or cannot be found."""
    import ast

    from auvpaper.config_sections import ConfigError

    target = kind.rpartition(":")[0]
    try:
        path = (Path(target) if target.endswith(".py")
                else Path(importlib.util.find_spec(target).origin))
        tree = ast.parse(path.read_text())
    except (AttributeError, ImportError, OSError, SyntaxError, TypeError, ValueError):
        return None
    for node in tree.body:
        if (isinstance(node, ast.Assign) and len(node.targets) == 1
                and isinstance(node.targets[0], ast.Name) and node.targets[0].id == "KIND"):
            call = node.value
            try:
                if not (isinstance(call, ast.Call) and getattr(call.func, "id", getattr(
                        call.func, "attr", None)) == "Kind"):
                    raise ValueError("not a call of Kind")
                args = [ast.literal_eval(a) for a in call.args]
                keywords = {k.arg: ast.literal_eval(k.value) for k in call.keywords}
                return Kind(*args, **keywords)
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"{path}: KIND must be Kind(...) with literal arguments "
                                  f"({exc}), got {ast.unparse(call)}") from None
    return None


def kind_of(kind: str) -> Kind:
    """The registry's entry of ``kind`` (a plug-in's declared entry or defaults for a
    ``module:function``)."""
    return KINDS.get(kind) or plugin_kind(kind)
