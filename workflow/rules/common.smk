# Helpers shared by all the workflow files. The configuration is validated once here, when the
# workflow is read (the package's loader: the JSON schema, the cross-field checks, the
# robustness sweeps and the layout families), so a bad config stops every snakemake command
# naming its key; each job's script builds the same typed config from snakemake.config (auvpaper.config.from_dict).

from auvpaper.config import from_dict, split_seeds
from auvpaper.provenance import code_digest
from auvpaper.sim.layouts import check_layouts
from auvpaper.study import demos_path, eval_dir, expert_dir, expert_of, run_dir
from auvpaper.sweeps import axis_label, check_sweeps
from auvpaper.variants import READS_NOMINAL_TRAINING, environment_params, training_environment

# A study variant that shares the nominal training (variants.smk) reads the nominal study's
# training files in place, under their own paths: `trained` flags them local(), which the
# module's path prefix leaves as they are, so the variant's jobs take the nominal files as inputs
# and the nominal training rules as their producers. The variant writes, links or touches none
# of them (Snakemake touches a job's outputs, never its inputs), so running it never makes the
# nominal study stale. The key is set by variants.smk only and removed before validation.
SHARES_NOMINAL_TRAINING = bool(config.pop(READS_NOMINAL_TRAINING, False))
CONFIG_SOURCE = "snakemake config (config.yaml + --configfile)"
STUDY_CONFIG = check_sweeps(from_dict(config, source=CONFIG_SOURCE))
TASKS = list(config["tasks"])
METHODS = list(config["methods"])
SEEDS = list(config["runs"]["seeds"])
EVAL_TASKS = list(config["evaluation"]["tasks"])
EXPERT_SEEDS = list(config["experts"]["seeds"])


def script_code(script):
    """The ``code`` param of the jobs running ``workflow/scripts/{script}``, a digest of the
    script and every auvpaper module it imports (auvpaper.provenance): editing that code reruns
    them (the params rerun trigger)."""
    return code_digest(f"{workflow.basedir}/workflow/scripts/{script}")


def trained(path):
    """``path``, a file the training chain writes (experts, selections, demonstrations, runs),
    as this study reads it: the nominal study's own file in a variant that shares the nominal
    training, else this study's."""
    return local(path) if SHARES_NOMINAL_TRAINING else path


def seed_groups(seeds, per_job):
    """``seeds`` split into training jobs of ``per_job`` seeds (0: all in one job)."""
    return [list(g) for g in split_seeds(seeds, per_job)]


def group_label(seeds):
    """Name of a training job's seed group, e.g. seeds1-10 or seeds3."""
    return f"seeds{seeds[0]}" + (f"-{seeds[-1]}" if len(seeds) > 1 else "")


def run_files(name, methods=METHODS, seeds=SEEDS):
    """File ``name`` of every run (``run_dir``), method-major as the scripts pair them."""
    return [trained(f"{run_dir(m, s)}/{name}") for m in methods for s in seeds]


def eval_files(name, methods=METHODS, seeds=SEEDS):
    """File ``name`` of every run's evaluation (``eval_dir``), method-major."""
    return [f"{eval_dir(m, s)}/{name}" for m in methods for s in seeds]


def expert_eval_files(name, replicates=EXPERT_SEEDS):
    """File ``name`` of every expert replicate's evaluation (``eval_dir("expert", k)``)."""
    return eval_files(name, ["expert"], replicates)


def expert_files(name, replicates=EXPERT_SEEDS):
    """File ``name`` of every expert replicate's folder (``expert_dir``), e.g. selection.csv."""
    return [trained(f"{expert_dir(k)}/{name}") for k in replicates]


def run_demos(method, seed):
    """The demonstration file run (method, seed) learns from, or None (IPPO): the optimal or
    sub-optimal file of expert replicate ``expert_of(seed, experts.seeds)``."""
    demos = config["methods"][method].get("demos")
    return trained(demos_path(expert_of(seed, EXPERT_SEEDS), demos)) if demos else None

# The config sections that define the environment (auvpaper.variants.ENVIRONMENT_SECTIONS).
# Every rule that rolls the environment out takes them as params, so editing one of them in
# config.yaml reruns it (Snakemake's params rerun trigger); the training chain takes them with
# the one task it trains on (a layout seen only in evaluation does not retrain anything).
ENVIRONMENT = environment_params(config)
TRAINING_ENVIRONMENT = training_environment(config)

# The training chain's rules (experts.smk, train.smk fill the list in as they define the rules):
# a study variant that shares the nominal training (variants.smk) runs none of them and reads
# their files in place (`trained`).
TRAINING_RULES = []


def load_study(module, study_config, prefix, exclude=()):
    """workflow/study.smk again as module ``module`` with its own config and every path under
    ``prefix``, its rules named ``{module}_{rule}`` (the rules in ``exclude`` left out):
    `use rule * from module [exclude ...] as module_*`, written as the call the parser makes
    of it, since the module's name is known only at run time (variants.smk, draws.smk)."""
    workflow.module(module, snakefile="../study.smk", config=study_config, prefix=prefix)
    workflow.userule(rules=["*"], from_module=module, exclude_rules=list(exclude),
                     name_modifier=f"{module}_*")(None)


def training_rule(name):
    """Register rule ``name`` of the training chain; returns ``name``."""
    TRAINING_RULES.append(name)
    return name


# The robustness sweeps (robustness.smk), checked with the config above.
SWEEPS = list(config["robustness"]["sweeps"])
ROBUSTNESS_WORLDS = ["nominal", *SWEEPS]  # the nominal world is shared by every sweep
SWEEP_LABELS = {name: axis_label(s) for name, s in STUDY_CONFIG.robustness.sweeps.items()}


def robustness_world_params(wildcards):
    """A world job's own config: its sweep (none for the nominal world), episodes and seed."""
    r = config["robustness"]
    return {"sweep": r["sweeps"].get(wildcards.world), "episodes": r["episodes"],
            "seed": r["seed"]}


# The generated-layout families (layouts.smk), checked with the config above.
check_layouts(STUDY_CONFIG)
LAYOUT_FAMILIES = list(config["layouts"]["families"])


def layout_family_params(wildcards):
    """A layout family job's own config: the shared layouts settings and its family's entry
    only, so editing one family reruns that family's job (and the tables), not the others."""
    lay = config["layouts"]
    return {**{k: v for k, v in lay.items() if k != "families"},
            "family": lay["families"][wildcards.family]}


# The hypothesis levels of the dense-closure gap (mechanism.smk, docs/mechanism.md).
MECHANISM_LEVELS = list(config["mechanism"]["levels"])


def mechanism_level_params(wildcards):
    """A level job's own config: its level's entry, the episodes and the seed, so that editing
    one level reruns that level's job (and the table), not the others."""
    m = config["mechanism"]
    return {"level": m["levels"][wildcards.level], "episodes": m["episodes"], "seed": m["seed"]}


RUN_BUDGET = {key: config["runs"][key] for key in ("episodes", "checkpoint_every")}


def method_params(method):
    """The config sections a run of ``method`` reads, by its kind (the rerun triggers)."""
    m = config["methods"][method]
    out = {"method": m, "training": config["training"], "networks": config["networks"],
           "environment": TRAINING_ENVIRONMENT}
    if m["kind"] in ("ippo", "magail"):
        out["runs"] = RUN_BUDGET
        out["ppo"] = config["ppo"][m["ppo"]]
    if m["kind"] == "magail":
        out["magail"] = config["magail"]
    if m["kind"] == "bc":
        out["bc"] = config["bc"]
    return out


# Every artifact the pipeline produces so far (rule all).
FINAL_OUTPUTS = [
    "results/calibration/vehicle.csv",
    "figures/vehicle_calibration.png",
    "figures/scenarios.png",
    *expert_files("selection.csv"),
    *[trained(demos_path(k, s)) for k in EXPERT_SEEDS for s in ("optimal", "suboptimal")],
    "results/summary/training.csv",
    "results/summary/experts.csv",
    "results/eval/summary.csv",
    "figures/fig08.png",
    "figures/fig08_extra.png",
    "figures/scores.png",
    "results/table3.csv",
    "figures/fig14.png",
    "results/claims.csv",
    "figures/fig09.png",
    "figures/fig12.png",
    "results/robustness/summary.csv",
    "figures/robustness.png",
    "results/columns/slopes.csv",
    "figures/columns.png",
    "results/benchmarks.csv",
]
