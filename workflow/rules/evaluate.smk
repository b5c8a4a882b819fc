# Evaluation of every final policy (and the optimal expert) on the tasks of evaluation.tasks.


rule evaluate_run:
    input:
        final="results/runs/{method}/seed{seed}/final.pt",
    output:
        metrics="results/eval/{method}/seed{seed}/metrics.csv",
        traces=expand("results/eval/{{method}}/seed{{seed}}/{task}.h5", task=EVAL_TASKS),
    params:
        evaluation=config["evaluation"],
        tasks=EVAL_TASKS,
        networks=config["networks"],
        environment=ENVIRONMENT,
    wildcard_constraints:
        method="|".join(METHODS),
        seed=r"\d+",
    log:
        "logs/eval/{method}_seed{seed}.log",
    benchmark:
        "benchmarks/evaluate_run/{method}_seed{seed}.tsv"
    threads: 1
    resources:
        # measured: 442 MB peak, 4-12 s
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/evaluate_run.py"


rule evaluate_expert:
    input:
        snapshots="results/experts/e{replicate}/train/snapshots.pt",
        selection="results/experts/e{replicate}/selection.csv",
    output:
        metrics="results/eval/expert/e{replicate}/metrics.csv",
        traces=expand("results/eval/expert/e{{replicate}}/{task}.h5", task=EVAL_TASKS),
    params:
        evaluation=config["evaluation"],
        tasks=EVAL_TASKS,
        networks=config["networks"],
        environment=ENVIRONMENT,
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
    input:
        runs=expand("results/eval/{method}/seed{seed}/metrics.csv", method=METHODS, seed=SEEDS),
        experts=expand("results/eval/expert/e{replicate}/metrics.csv", replicate=EXPERT_SEEDS),
    output:
        summary="results/eval/summary.csv",
    params:
        methods=config["methods"],
        expert_seeds=EXPERT_SEEDS,
    log:
        "logs/evaluation_summary.log",
    localrule: True
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/evaluation_summary.py"


rule expert_summary:
    input:
        selections=[f"{expert_dir(k)}/selection.csv" for k in EXPERT_SEEDS],
        metrics=expand("results/eval/expert/e{replicate}/metrics.csv", replicate=EXPERT_SEEDS),
    output:
        csv="results/summary/experts.csv",
    params:
        expert_seeds=EXPERT_SEEDS,
    log:
        "logs/expert_summary.log",
    localrule: True
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/expert_summary.py"


rule delay_sweep:
    input:
        finals=expand("results/runs/{method}/seed{seed}/final.pt",
                      method=config["delay_sweep"]["method"], seed=SEEDS),
    output:
        episodes="results/delay/episodes.csv",
        steps="results/delay/steps.csv",
        example="results/delay/example.csv",
    params:
        delay_sweep=config["delay_sweep"],
        seeds=SEEDS,
        greedy=config["evaluation"]["greedy"],
        environment=ENVIRONMENT,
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
