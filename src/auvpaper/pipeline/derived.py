"""The derived studies: the study again under another assumption or with more of it, each a
Snakemake module with its own prefix that reads the nominal study's files wherever its jobs
would repeat them: variants (config key ``variants``, ``results/variants/{name}/``), trained
formations (``formations``), the mechanism levels and their more seeds (``mechanism``), the
methods beyond the paper (``more_methods``) and the second draws (``draws``).

A variant is a YAML file merged over the study's config like ``--configfile``; its name is the
file's stem and its first line, a comment, says why it exists. The workflow runs each variant's
study into ``results/variants/{name}/`` (a Snakemake module with that prefix) and compares the
verdicts of every study in one matrix (``auvpaper.eval.matrix``). A variant whose training
would be the nominal study's, job by job (``shared_training``: the job's declared reads,
auvpaper.pipeline.reads, are the nominal's), reads the nominal files instead of repeating them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from auvpaper.config import ConfigError, deep_merge, drop_removed, from_dict
from auvpaper.pipeline.reads import declared, entry_of

NAME = re.compile(r"[a-z][a-z0-9_]*")
PREFIX = "results/variants"

# Set in the module config of a variant (``SharedTraining.as_mark``), and removed by the workflow
# (workflow/rules/common.smk) before the config is validated: its study then reads the shared
# nominal training files in place instead of training its own.
READS_NOMINAL_TRAINING = "_reads_nominal_training"


@dataclass(frozen=True)
class Variant:
    name: str
    path: str
    reason: str
    config: dict[str, Any]  # the merged config its study runs with (no variants of its own)


EXPERT_ENTRIES = ("train_expert", "select_experts", "export_demos")  # the experts' chain
EVALUATION_ENTRIES = ("evaluate_runs", "evaluate_expert")  # a run's and an expert's evaluation


@dataclass(frozen=True)
class SharedTraining:
    """What of the nominal study's training a study reads in place instead of training: the
    experts' chain (every replicate's expert, selection and demonstrations) and the runs of
    the methods in ``methods``; the rest it trains itself. With ``evaluation``, it reads the
    nominal evaluation of what it shares too."""

    experts: bool
    methods: tuple[str, ...]
    all_methods: tuple[str, ...]  # the study's own methods
    evaluation: bool = False  # it evaluates as the nominal study: the shared runs' evaluation too

    @property
    def everything(self) -> bool:
        return self.experts and set(self.methods) == set(self.all_methods)

    @property
    def nothing(self) -> bool:
        return not self.experts and not self.methods

    def reason(self) -> str:
        """What is shared, in words, appended to a variant's reason in the claims matrix."""
        if self.everything:
            return (" Shares the nominal training: its claims about learning are the nominal "
                    "ones by construction.")
        parts = (["experts and demonstrations"] if self.experts else []) + (
            [f"runs of {', '.join(self.methods)}"] if self.methods else [])
        return f" Shares the nominal {' and '.join(parts)}." if parts else ""

    def as_mark(self, home: str = "") -> dict[str, Any]:
        return {"experts": self.experts, "methods": list(self.methods),
                "evaluation": self.evaluation, "home": home}


def _same_reads(entry: str, config: dict[str, Any], nominal: dict[str, Any],
                **names: str) -> bool:
    try:
        return declared(entry, config, **names) == declared(entry, nominal, **names)
    except ConfigError:  # a path the nominal study lacks (a method of the variant only)
        return False


def shared_training(config: dict[str, Any], nominal: dict[str, Any]) -> SharedTraining:
    """Which training jobs of the study ``config`` would be the nominal study's, bit for bit:
    those whose declared reads (auvpaper.pipeline.reads) are the nominal's, whose inputs are
    shared too (an imitation run needs the nominal demonstrations), and whose seeds or
    replicates the nominal study trains (a subset of them: a run depends on its own seed only)."""
    def subset(key: str) -> bool:
        return set(config[key]["seeds"]) <= set(nominal[key]["seeds"])

    experts = subset("experts") and all(_same_reads(e, config, nominal) for e in EXPERT_ENTRIES)
    methods = tuple(
        m for m in config["methods"]
        if m in nominal["methods"] and subset("runs")
        and entry_of("train_run", config, m) == entry_of("train_run", nominal, m)
        and _same_reads(entry_of("train_run", config, m), config, nominal, method=m)
        and (experts or not config["methods"][m].get("demos")))
    evaluation = all(_same_reads(e, config, nominal) for e in EVALUATION_ENTRIES) \
        and set(config["evaluation"]["tasks"]) == set(nominal["evaluation"]["tasks"])
    return SharedTraining(experts, methods, tuple(config["methods"]), evaluation)


def module_config(variant: Variant, shared: SharedTraining, home: str = "") -> dict[str, Any]:
    """The config a variant's study module is loaded with: its merged config, marked with what
    it reads of the training of the study it derives from, and that study's folder ``home``
    ("": the nominal study; a draw's folder for the draw's more seeds). A fresh dict each time:
    the workflow removes the mark."""
    return {**variant.config, READS_NOMINAL_TRAINING: shared.as_mark(home)}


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
    return overlay_variant(name, where, first.lstrip("# ").strip(), overlay, base, str(path))


def overlay_variant(name: str, where: str, reason: str, overlay: dict[str, Any],
                    base: dict[str, Any], path: str = "") -> Variant:
    """The study ``overlay`` merged over the config ``base`` makes (a variant file's, or a
    retrained mechanism level's); errors name ``where``."""
    for own in ("variants", "formations", "more_methods", "three_d_study"):
        if own in overlay:
            raise ConfigError(f"{where}: a variant cannot list {own} of its own")
    merged = drop_removed(deep_merge(base, overlay))
    merged["variants"] = []
    merged["formations"] = []
    merged.pop("more_methods", None)
    merged.pop("three_d_study", None)
    # the robustness sweeps perturb the nominal world (each lists the nominal value), so a
    # variant's study runs none unless its file lists its own
    if "sweeps" not in overlay.get("robustness", {}):
        merged["robustness"]["sweeps"] = {}
    from_dict(merged, source=where)  # the schema and the cross-field checks, naming the file
    return Variant(name, path or where, reason, merged)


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


THREE_D_PREFIX = "results/three_d"  # the study on the 3-D tasks (config key three_d_study)
MECHANISM_PREFIX = "results/mechanism/studies"
METHODS_PREFIX = "results/methods"  # the methods beyond the paper's (config key more_methods)
# what a retrained level may not change: the world and the evaluation (its policies are played
# in the nominal world, beside the nominal ones) and the seeds (the same runs, retrained)
RETRAINED_FIXED = ("sim", "vehicle", "current", "sensors", "world", "formation", "tasks",
                   "actions", "rewards", "termination", "tracking_error", "observation_scale",
                   "evaluation", "variants", "formations", "draws", "mechanism",
                   "more_methods", "three_d", "three_d_study")


def mechanism_prefix(name: str) -> str:
    """The folder the study of retrained mechanism level ``name`` writes into."""
    return f"{MECHANISM_PREFIX}/{name}"


def retrained_variants(base: dict[str, Any]) -> list[Variant]:
    """The studies of the retrained mechanism levels (config ``mechanism.retrained``): each
    level's ``changes`` merged over ``base``; an overlay of the world, the evaluation or the
    seeds, or a name an evaluation-only level also has, is an error naming the level."""
    m = base["mechanism"]
    out = []
    for name, level in m.get("retrained", {}).items():
        where = f"config key mechanism.retrained.{name}"
        if not NAME.fullmatch(name) or name in m["levels"]:
            raise ConfigError(f"{where}: the name must be lower-case letters, digits and _ "
                              "(it names rules) and differ from every mechanism.levels name")
        changes = level["changes"]
        fixed = sorted(set(changes) & set(RETRAINED_FIXED))
        seeds = [k for k in ("runs", "experts") if "seeds" in changes.get(k, {})]
        if fixed or seeds:
            raise ConfigError(f"{where}.changes: {fixed + [f'{k}.seeds' for k in seeds]} may "
                              "not change: a retrained level changes the training only, its "
                              "seeds are the nominal ones and it plays in the nominal world")
        out.append(overlay_variant(name, where, level["what"], changes, base))
    return out


MORE_SEEDS_PREFIX = "results/mechanism/more_seeds"
SEEDS_PER_JOB = 10  # the more seeds train in groups of ten: MAGAIL's first ten are one job


def more_seeds(base: dict[str, Any]) -> dict[str, list[int]]:
    """The seeds of hypothesis 1 (config ``mechanism.more_seeds``) beyond ``runs.seeds``, by
    method (roles baseline and imitation_optimal): the next after the largest run seed."""
    m, roles = base["mechanism"].get("more_seeds"), base["roles"]
    if not m:
        return {}
    first = max(base["runs"]["seeds"]) + 1
    return {roles[role]: list(range(first, first + m[role]))
            for role in ("baseline", "imitation_optimal") if m[role]}


def more_seeds_prefix(home: str = "") -> str:
    """The folder hypothesis 1's more seeds of the study in folder ``home`` train into ("": the
    nominal study's)."""
    return f"{home}/{MORE_SEEDS_PREFIX}" if home else MORE_SEEDS_PREFIX


def more_seeds_variant(base: dict[str, Any]) -> Variant | None:
    """The study that trains hypothesis 1's seeds: the study with ``runs.seeds`` the more
    seeds (of which only the two methods' runs are asked for), sharing the nominal experts and
    demonstrations; None without ``mechanism.more_seeds``."""
    seeds = sorted({s for ss in more_seeds(base).values() for s in ss})
    if not seeds:
        return None
    return overlay_variant("more_seeds", "config key mechanism.more_seeds",
                           "more seeds of IPPO and MAGAIL-optimal",
                           {"runs": {"seeds": seeds, "seeds_per_job": SEEDS_PER_JOB}}, base)


DRAWS_PREFIX = "results/draws"
# The rollout seeds a draw moves (config section, key): every stream of episodes the study draws
# besides the training runs' own (those follow the run seeds and expert replicates).
ROLLOUT_SEEDS = (("experts", "select_seed"), ("demos", "seed"), ("evaluation", "seed"),
                 ("delay_sweep", "seed"), ("robustness", "seed"), ("columns", "seed"),
                 ("layouts", "seed"), ("mechanism", "seed"))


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
