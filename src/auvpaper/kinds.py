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
(``auvpaper.rl.runs.run_group``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Kind:
    name: str
    trainer: str  # "ppo" (auvpaper.rl.train), "bc" (auvpaper.rl.bc), "plugin" (rl.methods)
    needs: tuple[str, ...] = ()  # keys a method of this kind must set (the schema's check)
    imitation: bool = False  # learns from its expert replicate's demonstrations
    critic: str | None = None  # a PPO kind's critics: "local" or "centralised" (MAPPO's)
    tables: tuple[str, ...] = ()  # per-run tables beside curve.csv and final.pt
    priority: int = 1  # its training jobs' scheduling priority (longest first)

    @property
    def ppo(self) -> bool:
        """Trained by PPO: snapshots every ``checkpoint_every`` episodes, may start from another
        method's policy (``methods.{name}.init``)."""
        return self.trainer == "ppo"


# Priorities: the longest jobs first once they can start (below the experts' 10, above the
# evaluations' 0); without them the scheduler ran evaluations while the last MAGAIL job waited.
KINDS = {k.name: k for k in (
    Kind("ippo", "ppo", needs=("ppo",), critic="local", tables=("diagnostics",), priority=2),
    Kind("mappo", "ppo", needs=("ppo",), critic="centralised", tables=("diagnostics",),
         priority=2),
    Kind("magail", "ppo", needs=("ppo", "demos", "sampling"), imitation=True, critic="local",
         tables=("diagnostics", "discriminator"), priority=3),
    Kind("bc", "bc", needs=("demos",), imitation=True),
)}
BUILTIN_KINDS = tuple(KINDS)  # the package's own trainers
PPO_KINDS = tuple(name for name, k in KINDS.items() if k.ppo)
IMITATION_KINDS = tuple(name for name, k in KINDS.items() if k.imitation)


def is_plugin(kind: str) -> bool:
    """A method kind that names a trainer outside the package (auvpaper.rl.methods)."""
    return kind not in KINDS


def plugin_kind(kind: str) -> Kind:
    """A plug-in's entry: it asks for what it needs itself (its method's ``demos`` makes it
    learn from demonstrations) and writes no tables."""
    return Kind(kind, "plugin")


def kind_of(kind: str) -> Kind:
    """The registry's entry of ``kind`` (a plug-in's defaults for a ``module:function``)."""
    return KINDS.get(kind) or plugin_kind(kind)
