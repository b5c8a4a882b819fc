# Robustness sweeps (config robustness, SPEC §12): every method's final policies (all seeds) on
# the evaluation tasks in perturbed worlds, one sweep at a time around the nominal world.
#
# A job per world: the nominal world once (shared by every sweep) and one per sweep for its other
# values, each running every policy on the same episodes in one batch per task. Each world job's
# params are its own sweep's entry, so editing one sweep reruns that sweep's job and the tables,
# not the other worlds.
# SWEEPS, ROBUSTNESS_WORLDS and robustness_world_params live in common.smk.

rule robustness_world:
    """Every final policy in one perturbed world of a sweep
    (results/robustness/worlds/{sweep}.csv)."""
    input:
        finals=run_files("final.pt"),
    output:
        csv="results/robustness/worlds/{world}.csv",
    params:
        code=script_code("robustness_world.py"),
        reads=lambda w: job_reads("robustness_world", world=w.world),
    wildcard_constraints:
        world="|".join(ROBUSTNESS_WORLDS),
    log:
        "logs/robustness/{world}.log",
    benchmark:
        "benchmarks/robustness_world/{world}.tsv"
    threads: 1
    resources:
        # measured (CI config): ~450 MB peak; default config ~20-40 s per sweep (README)
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/robustness_world.py"


rule robustness_tables:
    """Each sweep's table with CIs, and the degradation summary over the sweeps."""
    input:
        worlds=expand("results/robustness/worlds/{world}.csv", world=ROBUSTNESS_WORLDS),
    output:
        tables=expand("results/robustness/{sweep}.csv", sweep=SWEEPS),
        summary="results/robustness/summary.csv",
        degradation="results/robustness/degradation.csv",
    params:
        code=script_code("robustness_tables.py"),
        reads=job_reads("robustness_tables"),
    log:
        "logs/robustness_tables.log",
    benchmark:
        "benchmarks/robustness_tables.tsv"
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/robustness_tables.py"


rule fig_robustness:
    """The robustness sweeps drawn (figures/robustness.png)."""
    input:
        tables=expand("results/robustness/{sweep}.csv", sweep=SWEEPS),
    output:
        png=report("figures/robustness.png", caption="../report/robustness.rst",
                   category="Figures"),
    params:
        code=script_code("fig_robustness.py"),
        sweeps=SWEEPS,
        labels=SWEEP_LABELS,
        reads=job_reads("fig_robustness"),
    log:
        "logs/fig_robustness.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/fig_robustness.py"
