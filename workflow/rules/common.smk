# Helpers shared by all the workflow files. The configuration is validated once here, when the
# workflow is read (auvpaper.config.from_dict: the JSON schema, the cross-field checks, the
# robustness sweeps and the layout families), so a bad config stops every snakemake command
# naming its key; each job's script builds the same typed config from snakemake.config.

from auvpaper.config import drop_removed, from_dict, is_plugin, kind_of, split_seeds
from auvpaper.pipeline.jobs import EXPERTS, parallel_jobs, training_jobs
from auvpaper.pipeline.reads import declared, entry_of
from auvpaper.pipeline.provenance import plugin_source, workflow_code_digest
from auvpaper.pipeline.study import demos_path, eval_dir, expert_dir, expert_of, run_dir
from auvpaper.pipeline.sweeps import axis_label
from auvpaper.pipeline.derived import (READS_NOMINAL_TRAINING, module_config, more_seeds_prefix,
                                       more_seeds_variant, shared_training)

# A study variant (variants.smk) reads the training files it shares with the nominal study
# (auvpaper.pipeline.derived.shared_training: the experts' chain, the runs of some methods) in place,
# under their own paths: `trained_expert` and `trained_run` flag them local(), which the
# module's path prefix leaves as they are, so its jobs take the nominal files as inputs and the
# nominal training rules as their producers, and the module defines no rule of its own for them
# (experts.smk, train.smk). It writes, links or touches none of them (Snakemake touches a job's
# outputs, never its inputs), so running it never makes the nominal study stale. Where its
# evaluation reads what the nominal one reads, it shares the shared runs' evaluation the same
# way (`evaluated`, evaluate.smk). The key is set by variants.smk only and removed before
# validation.
# A draw's more seeds (draws.smk) share the draw's files the same way: the mark's ``home`` names
# the draw's folder. A study with no mark (the nominal one, a draw) derives from none: it hosts
# the parts of the mechanism study that play its own policies (study.smk).
drop_removed(config)  # the named entries an overlay set to null (auvpaper.config.drop_removed)
STANDALONE = READS_NOMINAL_TRAINING not in config
_SHARED = config.pop(READS_NOMINAL_TRAINING, None) or {"experts": False, "methods": []}
_HOME = _SHARED.get("home", "")  # the folder of the study whose files it shares ("": nominal)
SHARED_EXPERTS = bool(_SHARED["experts"])
SHARED_METHODS = frozenset(_SHARED["methods"])
SHARED_EVALUATION = bool(_SHARED.get("evaluation"))  # the shared runs' evaluation too
# The resources of a table, figure or summary job (one core; most rules): under 1 GB, minutes.
SMALL_JOB = {"mem_mb": 1000, "runtime": 5}
CONFIG_SOURCE = "snakemake config (config.yaml + --configfile)"
STUDY_CONFIG = from_dict(config, source=CONFIG_SOURCE)
TASKS = list(STUDY_CONFIG.tasks)
METHODS = list(STUDY_CONFIG.methods)
SEEDS = list(STUDY_CONFIG.runs.seeds)
EVAL_TASKS = list(STUDY_CONFIG.evaluation.tasks)
EXPERT_SEEDS = list(STUDY_CONFIG.experts.seeds)
# The jobs that run at once (--cores here; no limit through a cluster executor) and, for
# seeds_per_job: auto, how many training jobs each stage splits into (auvpaper.pipeline.jobs).
PARALLEL = parallel_jobs(workflow._cores, workflow.local_exec, workflow.remote_exec)
TRAINING_JOBS = training_jobs(STUDY_CONFIG, PARALLEL,
                              [m for m in METHODS if m not in SHARED_METHODS],
                              experts_trained=not SHARED_EXPERTS)


def script_code(script):
    """The ``code`` param of the jobs running ``workflow/scripts/{script}``, a digest of the
    script and every auvpaper module it imports (auvpaper.pipeline.provenance): editing that code reruns
    them (the params rerun trigger)."""
    return workflow_code_digest(f"{workflow.basedir}/workflow/scripts/{script}")


def method_code(method):
    """The ``code`` param of a method's training jobs: the training script's digest and, for a
    plug-in kind, its trainer's file and what that imports of the package (an edit of the
    plug-in reruns its runs)."""
    kind = STUDY_CONFIG.methods[method].kind
    code = script_code("train_run.py")
    return f"{code}+{workflow_code_digest(plugin_source(kind))}" if is_plugin(kind) else code


def job_reads(entry, **names):
    """The ``reads`` param of a job of entry point ``entry``: what it reads of the config, path
    by path (auvpaper.pipeline.reads.READS), so editing any of those keys reruns it (the params
    rerun trigger) and editing another key does not; ``names`` fill the paths' ``{name}``."""
    return declared(entry, config, **names)


def shared_file(path):
    """``path`` of the study this one shares files with (the nominal study, or the draw in
    folder ``_HOME``), flagged local() so that this module's prefix leaves it as it is."""
    return local(f"{_HOME}/{path}" if _HOME else path)


def trained_expert(path):
    """``path``, a file of the experts' chain (expert, selection, demonstrations), as this
    study reads it: the nominal study's own file where it shares them, else this study's."""
    return shared_file(path) if SHARED_EXPERTS else path


def trained_run(method, path):
    """``path``, a file of a run of ``method``, as this study reads it (``trained_expert``)."""
    return shared_file(path) if method in SHARED_METHODS else path


def seed_groups(seeds, per_job, stage):
    """``seeds`` split into training jobs of ``per_job`` seeds (0: all in one job; "auto": the
    jobs ``TRAINING_JOBS`` gives ``stage``, a method or EXPERTS)."""
    return [list(g) for g in split_seeds(seeds, per_job, TRAINING_JOBS.get(stage, 1))]


def group_label(seeds):
    """Name of a training job's seed group, e.g. seeds1-10 or seeds3."""
    return f"seeds{seeds[0]}" + (f"-{seeds[-1]}" if len(seeds) > 1 else "")


def run_files(name, methods=METHODS, seeds=SEEDS):
    """File ``name`` of every run (``run_dir``), method-major as the scripts pair them."""
    return [trained_run(m, f"{run_dir(m, s)}/{name}") for m in methods for s in seeds]


def shares_evaluation(method):
    """Whether this study reads the nominal evaluation of ``method``'s runs (or of the
    experts, ``method`` "expert"): it shares those runs and evaluates as the nominal study."""
    shared = SHARED_EXPERTS if method == "expert" else method in SHARED_METHODS
    return SHARED_EVALUATION and shared


def evaluated(method, path):
    """``path``, a file of the evaluation of ``method``'s runs, as this study reads it: the
    nominal study's own file where it shares that evaluation, else this study's."""
    return shared_file(path) if shares_evaluation(method) else path


def eval_files(name, methods=METHODS, seeds=SEEDS):
    """File ``name`` of every run's evaluation (``eval_dir``), method-major."""
    return [evaluated(m, f"{eval_dir(m, s)}/{name}") for m in methods for s in seeds]


def expert_eval_files(name, replicates=EXPERT_SEEDS):
    """File ``name`` of every expert replicate's evaluation (``eval_dir("expert", k)``)."""
    return eval_files(name, ["expert"], replicates)


def expert_files(name, replicates=EXPERT_SEEDS):
    """File ``name`` of every expert replicate's folder (``expert_dir``), e.g. selection.csv."""
    return [trained_expert(f"{expert_dir(k)}/{name}") for k in replicates]


def run_demos(method, seed):
    """The demonstration file run (method, seed) learns from, or None (IPPO): the optimal or
    sub-optimal file of expert replicate ``expert_of(seed, experts.seeds)``."""
    demos = STUDY_CONFIG.methods[method].demos
    return trained_expert(demos_path(expert_of(seed, EXPERT_SEEDS), demos)) if demos else None


def init_files(method, seeds):
    """The final policies the actors of ``method``'s runs of ``seeds`` start from
    (``methods.{method}.init``: that method's runs of the same seeds), or none."""
    init = STUDY_CONFIG.methods[method].init
    return run_files("final.pt", [init], seeds) if init else []


def load_study(module, study_config, prefix):
    """workflow/study.smk again as module ``module`` with its own config and every path under
    ``prefix``, its rules named ``{module}_{rule}``: `use rule * from module as module_*`,
    written as the call the parser makes of it, since the module's name is known only at run
    time. Every study of another config is wired by it: variants, formations, draws and the
    mechanism's retrained levels and more seeds."""
    workflow.module(module, snakefile="../study.smk", config=study_config, prefix=prefix)
    workflow.userule(rules=["*"], from_module=module, name_modifier=f"{module}_*")(None)


def load_more_seeds(module, base, home=""):
    """Hypothesis 1's more seeds (mechanism.more_seeds) of the study of config ``base`` in
    folder ``home`` ("": the nominal study; a draw's folder): a study module of the more seeds
    under ``more_seeds_prefix(home)`` that shares that study's experts and demonstrations, of
    whose rules only the two methods' training runs are asked for. Nothing without the key."""
    more = more_seeds_variant(base)
    if more is not None:
        load_study(module, module_config(more, shared_training(more.config, base), home),
                   more_seeds_prefix(home))


# The robustness sweeps (robustness.smk), checked with the config above.
SWEEPS = list(STUDY_CONFIG.robustness.sweeps)
ROBUSTNESS_WORLDS = ["nominal", *SWEEPS]  # the nominal world is shared by every sweep
SWEEP_LABELS = {name: axis_label(s) for name, s in STUDY_CONFIG.robustness.sweeps.items()}


# The generated-layout families (layouts.smk), checked with the config above.
LAYOUT_FAMILIES = list(STUDY_CONFIG.layouts.families)


# The hypothesis levels of the dense-closure gap (mechanism.smk, docs/mechanism.md).
MECHANISM_LEVELS = list(STUDY_CONFIG.mechanism.levels)


def mechanism_policies(level):
    """What evaluation-only level ``level`` plays: every final policy, or at a budget level
    (``budget`` < 1) the snapshots of every run that keeps them."""
    if STUDY_CONFIG.mechanism.levels[level].budget >= 1:
        return run_files("final.pt")
    return run_files("snapshots.pt", [m for m in METHODS  # the runs that keep snapshots
                                      if kind_of(STUDY_CONFIG.methods[m].kind).ppo])


def study_file(prefix, path, shared):
    """``path`` of another study under ``prefix`` (a retrained mechanism level, the methods
    study): its own file, or the nominal one when the study shares it."""
    return path if shared else f"{prefix}/{path}"


def study_run_files(prefix, shared, name, methods=METHODS):
    """File ``name`` of every run of that study, method-major (``shared``, a SharedTraining,
    says which runs are the nominal ones)."""
    return [study_file(prefix, f"{run_dir(m, s)}/{name}", m in shared.methods)
            for m in methods for s in SEEDS]


# Every artifact the pipeline produces so far (rule all).
FINAL_OUTPUTS = [
    "results/calibration/vehicle.csv",
    "figures/vehicle_calibration.png",
    "figures/scenarios.png",
    *expert_files("selection.csv"),
    *[trained_expert(demos_path(k, s)) for k in EXPERT_SEEDS for s in ("optimal", "suboptimal")],
    "results/summary/training.csv",
    "results/summary/experts.csv",
    "results/eval/summary.csv",
    "figures/fig08.png",
    "figures/fig08_extra.png",
    "figures/scores.png",
    "results/table3.csv",
    "figures/fig14.png",
    "results/claims.csv",
    "results/reference.json",
    "figures/fig09.png",
    "figures/fig12.png",
    "results/robustness/summary.csv",
    "figures/robustness.png",
    "results/columns/slopes.csv",
    "figures/columns.png",
    "results/benchmarks.csv",
]
