# Evaluation of every final policy (and the optimal expert) on the tasks of evaluation.tasks.


# Each job evaluates a group of seeds of one method in one process, grouped like the training
# jobs (runs.seeds_per_job; 0: all seeds of a method in one job), which saves a Python start-up
# (~4 s of torch, numba and pandas imports) per run. Every run keeps its own outputs in
# results/eval/{method}/seed{s}/, the same whatever group evaluated it, so runs.seeds_per_job is
# not a rerun trigger: the seeds come from the output folders, not from params, and the inputs
# are the final policies of all the method's seeds (the same set however the seeds are grouped).

# A study that shares a method's runs and their evaluation (common.smk, `evaluated`) defines
# no evaluation rule of its own for them.
for _method in [m for m in METHODS if not shares_evaluation(m)]:
    for _seeds in seed_groups(SEEDS, STUDY_CONFIG.runs.seeds_per_job, _method):

        rule:
            """Evaluate a group of seeds of one method on every evaluation task: metrics per run
            and task, and each task's traces in HDF5."""
            name:
                f"evaluate_{_method}_{group_label(_seeds)}"
            input:
                finals=run_files("final.pt", [_method]),
            output:
                metrics=eval_files("metrics.csv", [_method], _seeds),
                traces=[f"{eval_dir(_method, s)}/{task}.h5"
                        for s in _seeds for task in EVAL_TASKS],
            params:
                code=script_code("evaluate_runs.py"),
                name=_method,
                reads=job_reads("evaluate_runs"),
            log:
                f"logs/eval/{_method}_{group_label(_seeds)}.log",
            benchmark:
                f"benchmarks/evaluate/{_method}_{group_label(_seeds)}.tsv"
            threads: 1
            resources:
                # measured: 465 MB peak for ten seeds (459 MB for one: the runs are evaluated
                # one after the other), 5-13 s per seed
                mem_mb=1000,
                runtime=5 + 1 * len(_seeds),
            script:
                "../scripts/evaluate_runs.py"


if not shares_evaluation("expert"):  # else it reads the nominal experts' evaluation

    rule evaluate_expert:
        """Evaluate one replicate's optimal expert pair on every evaluation task (metrics and
        traces)."""
        input:
            snapshots=trained_expert("results/experts/e{replicate}/train/snapshots.pt"),
            selection=trained_expert("results/experts/e{replicate}/selection.csv"),
        output:
            metrics=f"{eval_dir('expert', '{replicate}')}/metrics.csv",
            traces=[f"{eval_dir('expert', '{replicate}')}/{task}.h5" for task in EVAL_TASKS],
        params:
            code=script_code("evaluate_expert.py"),
            reads=job_reads("evaluate_expert"),
        wildcard_constraints:
            replicate=r"\d+",
        log:
            "logs/eval/expert_e{replicate}.log",
        benchmark:
            "benchmarks/evaluate_expert/e{replicate}.tsv"
        threads: 1
        resources:
            # measured: 440 MB peak, 5-15 s
            mem_mb=1000,
            runtime=5,
        script:
            "../scripts/evaluate_expert.py"


rule evaluation_summary:
    """Every evaluated run's metrics in one table, with its expert replicate
    (results/eval/summary.csv)."""
    input:
        runs=eval_files("metrics.csv"),
        experts=expert_eval_files("metrics.csv"),
    output:
        summary="results/eval/summary.csv",
    params:
        code=script_code("evaluation_summary.py"),
        reads=job_reads("evaluation_summary"),
    log:
        "logs/evaluation_summary.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/evaluation_summary.py"


rule expert_summary:
    """The expert replicates' chosen pairs, returns and evaluation, and their spread
    (results/summary/experts.csv)."""
    input:
        selections=expert_files("selection.csv"),
        metrics=expert_eval_files("metrics.csv"),
    output:
        csv="results/summary/experts.csv",
    params:
        code=script_code("expert_summary.py"),
        reads=job_reads("expert_summary"),
    log:
        "logs/expert_summary.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/expert_summary.py"


rule delay_sweep:
    """MAGAIL-optimal's final policies with delayed leader positions (Fig 14's data): per delay
    and seed, episodes and steps."""
    input:
        finals=run_files("final.pt", [STUDY_CONFIG.delay_sweep.method]),
    output:
        episodes="results/delay/episodes.csv",
        steps="results/delay/steps.csv",
        example="results/delay/example.csv",
    params:
        code=script_code("delay_sweep.py"),
        reads=job_reads("delay_sweep"),
    log:
        "logs/delay_sweep.log",
    benchmark:
        "benchmarks/delay_sweep.tsv"
    threads: 1
    resources:
        # measured: 419 MB peak, 7 s
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/delay_sweep.py"
