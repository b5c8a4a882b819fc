# Training runs of every method (config key methods) over the seeds (runs.seeds), and the
# training summary. MAGAIL and BC read the demonstrations named by their method.


rule train_run:
    input:
        demos=demos_for,
    output:
        curve="results/runs/{method}/seed{seed}/curve.csv",
        final="results/runs/{method}/seed{seed}/final.pt",
    params:
        method=lambda wildcards: config["methods"][wildcards.method],
        runs=config["runs"],
        magail=config["magail"],
        bc=config["bc"],
        training=config["training"],
        networks=config["networks"],
        ppo=config["ppo"],
        environment=ENVIRONMENT,
    wildcard_constraints:
        method="|".join(METHODS),
        seed=r"\d+",
    log:
        "logs/train/{method}_seed{seed}.log",
    benchmark:
        "benchmarks/train_run/{method}_seed{seed}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    script:
        "../scripts/train_run.py"


rule training_summary:
    input:
        curves=expand("results/runs/{method}/seed{seed}/curve.csv", method=METHODS, seed=SEEDS),
        selection="results/experts/selection.csv",
    output:
        summary="results/summary/training.csv",
    params:
        methods=METHODS,
        seeds=SEEDS,
    log:
        "logs/training_summary.log",
    localrule: True
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/training_summary.py"
