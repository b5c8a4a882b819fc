# Experts (SPEC §7): IPPO on the evaluation rewards, one independent replicate per experts.seeds
# value (results/experts/e{k}/...), selection of optimal and sub-optimal policies among each
# replicate's snapshots, and their demonstrations in HDF5 (results/demos/e{k}/...). The
# replicates train as seed groups (runs.seeds_per_job), like the method runs.

# A study that shares the nominal experts (common.smk, SHARED_EXPERTS) defines none of these
# rules: it reads the nominal files in place.
_EXPERT_GROUPS = [] if SHARED_EXPERTS else seed_groups(
    EXPERT_SEEDS, STUDY_CONFIG.experts.seeds_per_job, EXPERTS)
for _seeds in _EXPERT_GROUPS:
    _outputs = {out: [f"{expert_dir(k)}/train/{name}" for k in _seeds]
                for out, name in (("curves", "curve.csv"), ("finals", "final.pt"),
                                  ("snapshots", "snapshots.pt"),
                                  ("diagnostics", "diagnostics.csv"))}

    rule:
        """Train a group of expert replicates (IPPO on the evaluation rewards): each one's
        learning curve, PPO diagnostics, policy snapshots and final policy."""
        name:
            f"train_expert_{group_label(_seeds)}"
        output:
            **_outputs,
        params:
            code=script_code("train_expert.py"),
            reads=job_reads("train_expert"),
        log:
            f"logs/train_expert/{group_label(_seeds)}.log",
        benchmark:
            f"benchmarks/train_expert/{group_label(_seeds)}.tsv"
        threads: 1
        priority: 10  # the experts are the critical path (MAGAIL and BC wait for them)
        resources:
            mem_mb=1000 + 200 * len(_seeds),
            runtime=15 + 10 * len(_seeds),
        script:
            "../scripts/train_expert.py"


SELECTION_OUTPUTS = {"selection": "results/experts/e{replicate}/selection.csv",
                     "candidates": "results/experts/e{replicate}/candidates.csv"}
DEMOS_OUTPUT = "results/demos/e{replicate}/{selection}.h5"  # auvpaper.pipeline.study.demos_path


if not SHARED_EXPERTS:

    rule select_experts:
        """Choose one replicate's optimal and sub-optimal pairs among its snapshots
        (selection.csv) from every snapshot's measured return (candidates.csv)."""
        input:
            snapshots="results/experts/e{replicate}/train/snapshots.pt",
        output:
            **SELECTION_OUTPUTS,
        params:
            code=script_code("select_experts.py"),
            reads=job_reads("select_experts"),
        wildcard_constraints:
            replicate=r"\d+",
        log:
            "logs/select_experts/e{replicate}.log",
        benchmark:
            "benchmarks/select_experts/e{replicate}.tsv"
        threads: 1
        priority: 10
        resources:
            **SMALL_JOB,
        script:
            "../scripts/select_experts.py"


    rule export_demos:
        """One replicate's demonstrations of a selection, rolled out and written to HDF5
        (results/demos/e{k}/{selection}.h5)."""
        input:
            snapshots="results/experts/e{replicate}/train/snapshots.pt",
            selection="results/experts/e{replicate}/selection.csv",
        output:
            demos=DEMOS_OUTPUT,
        params:
            code=script_code("export_demos.py"),
            reads=job_reads("export_demos"),
        wildcard_constraints:
            replicate=r"\d+",
            selection="optimal|suboptimal",
        log:
            "logs/export_demos/e{replicate}_{selection}.log",
        benchmark:
            "benchmarks/export_demos/e{replicate}_{selection}.tsv"
        threads: 1
        priority: 10
        resources:
            **SMALL_JOB,
        script:
            "../scripts/export_demos.py"
