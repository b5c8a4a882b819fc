"""Study variants (config key ``variants``): the whole study again under another assumption.

A variant is a YAML file merged over the study's config like ``--configfile``; its name is the
file's stem and its first line, a comment, says why it exists. The workflow runs each variant's
study into ``results/variants/{name}/`` (a Snakemake module with that prefix) and compares the
verdicts of every study in one matrix (``auvpaper.eval.matrix``). A variant whose training
would be the nominal study's (``shares_training``: it changes evaluation keys only) reuses the
nominal training instead of repeating it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from auvpaper.config import ConfigError, deep_merge, from_dict

NAME = re.compile(r"[a-z][a-z0-9_]*")
PREFIX = "results/variants"

# The config sections that define the environment (vehicle, world, tasks, rewards, what the
# policies see): every rule that rolls the environment out takes them as params (its rerun
# trigger).
ENVIRONMENT_SECTIONS = ("sim", "vehicle", "current", "sensors", "world", "formation", "tasks",
                        "actions", "rewards", "termination", "tracking_error",
                        "observation_scale")
TRAINING_TASK = "original"  # the one task experts and runs train on (SPEC §7; rl.train)
# What the training chain (experts, their selection and demonstrations, every run) reads besides
# the environment; the seed-grouping keys are left out (no run depends on its group).
TRAINING_SECTIONS = ("ppo", "networks", "training", "experts", "demos", "magail", "methods",
                     "runs", "bc")
GROUPING_KEYS = ("seeds_per_job",)
# Set in the module config of a variant that shares the nominal training, and removed by the
# workflow (workflow/rules/common.smk) before the config is validated: its study then reads the
# nominal training files in place instead of training its own.
READS_NOMINAL_TRAINING = "_reads_nominal_training"


@dataclass(frozen=True)
class Variant:
    name: str
    path: str
    reason: str
    config: dict[str, Any]  # the merged config its study runs with (no variants of its own)


def environment_params(config: dict[str, Any]) -> dict[str, Any]:
    """The environment sections of ``config``: the params of every rule that rolls it out."""
    return {key: config[key] for key in ENVIRONMENT_SECTIONS}


def training_environment(config: dict[str, Any]) -> dict[str, Any]:
    """The environment the training chain sees: every section, but of the tasks only the one it
    trains on, so that a layout seen only in evaluation (the dense closure) is no rerun trigger
    of the training."""
    env = environment_params(config)
    env["tasks"] = {TRAINING_TASK: config["tasks"][TRAINING_TASK]}
    return env


def training_view(config: dict[str, Any]) -> dict[str, Any]:
    """Everything the training chain's jobs read (a superset of their params): two studies
    whose views are equal train the same experts and runs, bit for bit."""
    view = {"environment": training_environment(config)}
    for key in TRAINING_SECTIONS:
        section = config[key]
        view[key] = ({k: v for k, v in section.items() if k not in GROUPING_KEYS}
                     if isinstance(section, dict) else section)
    return view


def shares_training(variant: Variant, nominal: dict[str, Any]) -> bool:
    """Whether ``variant`` changes only keys its training does not read, so that its study can
    use the nominal study's experts, demonstrations and runs (the same seeds and replicates)."""
    return training_view(variant.config) == training_view(nominal)


def module_config(variant: Variant, shared: bool) -> dict[str, Any]:
    """The config a variant's study module is loaded with: its merged config, marked when it
    reads the nominal training (a fresh dict each time: the workflow removes the mark)."""
    return {**variant.config, **({READS_NOMINAL_TRAINING: True} if shared else {})}


def variant_prefix(name: str) -> str:
    """The folder a variant's study writes into (every path of the study under it)."""
    return f"{PREFIX}/{name}"


def read_variant(path: str | Path, base: dict[str, Any], key: str = "variants") -> Variant:
    """The variant in ``path`` merged over the config ``base``; any error names the file and
    the config key that lists it (``variants``, or ``formations`` for the trained formations,
    which are studies of the same kind)."""
    path = Path(path)
    where = f"variant file {path} (config key {key})"
    name = path.stem
    if not NAME.fullmatch(name):
        raise ConfigError(f"{where}: the name {name!r} (the file's stem) must be lower-case "
                          "letters, digits and _, starting with a letter (it names rules)")
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{where}: cannot be read: {exc.strerror}") from None
    first = text.lstrip().splitlines()[0] if text.strip() else ""
    if not first.startswith("#"):
        raise ConfigError(f"{where}: the first line must be a comment saying why the variant "
                          "exists")
    try:
        overlay = yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"{where}: not valid YAML: {exc}") from None
    if not isinstance(overlay, dict):
        raise ConfigError(f"{where}: must be a mapping of config keys, got "
                          f"{type(overlay).__name__}")
    for own in ("variants", "formations"):
        if own in overlay:
            raise ConfigError(f"{where}: a variant cannot list {own} of its own")
    merged = deep_merge(base, overlay)
    merged["variants"] = []
    merged["formations"] = []
    # the robustness sweeps perturb the nominal world (each lists the nominal value), so a
    # variant's study runs none unless its file lists its own
    if "sweeps" not in overlay.get("robustness", {}):
        merged["robustness"]["sweeps"] = {}
    from_dict(merged, source=where)  # the schema and the cross-field checks, naming the file
    return Variant(name, str(path), first.lstrip("# ").strip(), merged)


def read_variants(paths: list[str], base: dict[str, Any], key: str = "variants"
                  ) -> list[Variant]:
    """Every variant of config key ``key`` (``variants`` or ``formations``), in order; names
    must differ."""
    variants = [read_variant(p, base, key) for p in paths]
    names = [v.name for v in variants]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ConfigError(f"config key {key}: the names {repeated} are used twice")
    return variants


FORMATIONS_PREFIX = "results/formations"


def formation_prefix(name: str) -> str:
    """The folder a trained formation's study writes into (docs/formations.md)."""
    return f"{FORMATIONS_PREFIX}/{name}"


def formation_length(formation: Variant, zero_shot: list[int]) -> int:
    """The column length of a trained formation's study, which the zero-shot columns
    (``zero_shot``, config key columns.followers) must hold to be compared with it."""
    n = int(formation.config["formation"]["followers"])
    if n not in zero_shot:
        raise ConfigError(f"formation file {formation.path} (config key formations): {n} "
                          f"followers, but the zero-shot columns (config key columns.followers) "
                          f"are {list(zero_shot)}: add {n} there to compare the two")
    return n


DRAWS_PREFIX = "results/draws"
# The rollout seeds a draw moves (config section, key): every stream of episodes the study draws
# besides the training runs' own (those follow the run seeds and expert replicates).
ROLLOUT_SEEDS = (("experts", "select_seed"), ("demos", "seed"), ("evaluation", "seed"),
                 ("delay_sweep", "seed"), ("robustness", "seed"), ("columns", "seed"),
                 ("layouts", "seed"))


def draw_prefix(k: int) -> str:
    """The folder draw ``k`` of the study writes into."""
    return f"{DRAWS_PREFIX}/{k}"


def draw_config(config: dict[str, Any], k: int) -> dict[str, Any]:
    """The config of draw ``k`` (config key ``draws``): the study as configured, every seed
    moved (run seeds and expert replicates by k x ``seed_step``, every rollout seed by k x
    ``rollout_seed_step``), so that it shares no random stream with the nominal study or
    another draw; no variants, formations or draws of its own."""
    steps = config["draws"]
    where = f"draw {k} (config key draws)"
    out = deep_merge(config, {})
    moved = {key: [int(s) + k * steps["seed_step"] for s in config[key]["seeds"]]
             for key in ("experts", "runs")}
    for key, seeds in moved.items():
        clash = sorted(set(seeds) & {int(s) for s in config[key]["seeds"]})
        if clash:
            raise ConfigError(f"{where}: draws.seed_step = {steps['seed_step']} moves {key}.seeds "
                              f"onto seeds {clash} of the nominal study; take a step larger "
                              "than the largest seed")
        out[key]["seeds"] = seeds
    for section, key in ROLLOUT_SEEDS:
        out[section][key] = int(config[section][key]) + k * steps["rollout_seed_step"]
    out["variants"], out["formations"] = [], []
    out["draws"] = {**steps, "count": 0}
    from_dict(out, source=where)
    return out
