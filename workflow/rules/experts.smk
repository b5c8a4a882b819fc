# Experts (SPEC §7): IPPO on the evaluation rewards, selection of optimal and sub-optimal
# policies among the snapshots, and their demonstrations in HDF5.


rule train_expert:
    output:
        curve="results/experts/train/curve.csv",
        final="results/experts/train/final.pt",
        snapshots="results/experts/train/snapshots.pt",
    params:
        # the config sections the result depends on (a change reruns the rule)
        experts=config["experts"],
        ppo=config["ppo"][config["experts"]["ppo"]],
        training=config["training"],
        networks=config["networks"],
        environment=ENVIRONMENT,
    log:
        "logs/train_expert.log",
    benchmark:
        "benchmarks/train_expert.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    script:
        "../scripts/train_expert.py"


rule select_experts:
    input:
        snapshots="results/experts/train/snapshots.pt",
    output:
        selection="results/experts/selection.csv",
        candidates="results/experts/candidates.csv",
    params:
        experts=config["experts"],
        environment=ENVIRONMENT,
    log:
        "logs/select_experts.log",
    benchmark:
        "benchmarks/select_experts.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/select_experts.py"


rule export_demos:
    input:
        snapshots="results/experts/train/snapshots.pt",
        selection="results/experts/selection.csv",
    output:
        demos="results/demos/{selection}.h5",
    params:
        demos=config["demos"],
        greedy=config["experts"]["greedy"],
        environment=ENVIRONMENT,
    wildcard_constraints:
        selection="optimal|suboptimal",
    log:
        "logs/export_demos_{selection}.log",
    benchmark:
        "benchmarks/export_demos/{selection}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/export_demos.py"
