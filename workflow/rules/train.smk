# Training runs of every method (config key methods) over the seeds (runs.seeds), and the
# training summary. Each job trains a group of seeds of one method in one process
# (runs.seeds_per_job; 0: all seeds of a method in one job); every run keeps its own outputs in
# results/runs/{method}/seed{s}/ and is bit-identical whatever group it was trained in, so
# runs.seeds_per_job is not a rerun trigger. MAGAIL and BC runs read the demonstrations of
# their expert replicate (auvpaper.pipeline.study.expert_of).

# What a run writes and its jobs' priority come from its kind (auvpaper.kinds): PPO kinds their
# snapshots (every checkpoint_every episodes and the final policy: the budget levels) and
# tables (diagnostics; MAGAIL the discriminator's), the longest jobs first once they can start.

for _method in [m for m in METHODS if m not in SHARED_METHODS]:  # shared: common.smk
    for _seeds in seed_groups(SEEDS, STUDY_CONFIG.runs.seeds_per_job, _method):
        _kind = kind_of(STUDY_CONFIG.methods[_method].kind)
        _outputs = {"curves": run_files("curve.csv", [_method], _seeds),
                    "finals": run_files("final.pt", [_method], _seeds),
                    **({"snapshots": run_files("snapshots.pt", [_method], _seeds)}
                       if _kind.ppo else {}),
                    **{table: run_files(f"{table}.csv", [_method], _seeds)
                       for table in _kind.tables}}

        rule:
            """Train a group of seeds of one method: each run's learning curve, final policy
            and, by its kind, snapshots, PPO diagnostics and the discriminator's table."""
            name:
                f"train_{_method}_{group_label(_seeds)}"
            input:
                # the demonstrations of every seed of the method, not only of this group's: the
                # set is then the same however the seeds are grouped (no rerun on regrouping)
                demos=sorted({d for s in SEEDS if (d := run_demos(_method, s))}),
                # the policies the actors start from (methods.{method}.init), this group's seeds
                inits=init_files(_method, _seeds),
            output:
                **_outputs,
            params:
                code=method_code(_method),
                name=_method,
                reads=job_reads(entry_of("train_run", config, _method), method=_method),
            log:
                f"logs/train/{_method}_{group_label(_seeds)}.log",
            benchmark:
                f"benchmarks/train/{_method}_{group_label(_seeds)}.tsv"
            threads: 1
            priority: _kind.priority
            resources:
                mem_mb=1000 + 200 * len(_seeds),
                runtime=10 + 5 * len(_seeds),
            script:
                "../scripts/train_run.py"


rule training_summary:
    """Every run's final and normalised returns, AUC and episodes to 90 %
    (results/summary/training.csv)."""
    input:
        curves=run_files("curve.csv"),
        selections=expert_files("selection.csv"),
    output:
        summary="results/summary/training.csv",
    params:
        code=script_code("training_summary.py"),
        reads=job_reads("training_summary"),
    log:
        "logs/training_summary.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/training_summary.py"
