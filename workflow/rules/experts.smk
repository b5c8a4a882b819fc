# Experts (SPEC §7): IPPO on the evaluation rewards, one independent replicate per experts.seeds
# value (results/experts/e{k}/...), selection of optimal and sub-optimal policies among each
# replicate's snapshots, and their demonstrations in HDF5 (results/demos/e{k}/...). The
# replicates train as seed groups (runs.seeds_per_job), like the method runs.

EXPERT_TRAINING = {key: config["experts"][key] for key in ("ppo", "episodes", "checkpoint_every")}

for _seeds in seed_groups(EXPERT_SEEDS, config["experts"]["seeds_per_job"]):
    _outputs = {out: [f"{expert_dir(k)}/train/{name}" for k in _seeds]
                for out, name in (("curves", "curve.csv"), ("finals", "final.pt"),
                                  ("snapshots", "snapshots.pt"),
                                  ("diagnostics", "diagnostics.csv"))}

    rule:
        name:
            training_rule(f"train_expert_{group_label(_seeds)}")
        output:
            **_outputs,
        params:
            code=script_code("train_expert.py"),
            # exactly the config the result depends on (a change reruns the rule)
            experts=EXPERT_TRAINING,
            ppo=config["ppo"][config["experts"]["ppo"]],
            training=config["training"],
            networks=config["networks"],
            environment=TRAINING_ENVIRONMENT,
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
DEMOS_OUTPUT = "results/demos/e{replicate}/{selection}.h5"  # auvpaper.study.demos_path
training_rule("select_experts")
training_rule("export_demos")


rule select_experts:
    input:
        snapshots="results/experts/e{replicate}/train/snapshots.pt",
    output:
        **SELECTION_OUTPUTS,
    params:
        code=script_code("select_experts.py"),
        experts={k: v for k, v in config["experts"].items() if k not in EXPERT_TRAINING},
        networks=config["networks"],
        environment=TRAINING_ENVIRONMENT,
    wildcard_constraints:
        replicate=r"\d+",
    log:
        "logs/select_experts/e{replicate}.log",
    benchmark:
        "benchmarks/select_experts/e{replicate}.tsv"
    threads: 1
    priority: 10
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/select_experts.py"


rule export_demos:
    input:
        snapshots="results/experts/e{replicate}/train/snapshots.pt",
        selection="results/experts/e{replicate}/selection.csv",
    output:
        demos=DEMOS_OUTPUT,
    params:
        code=script_code("export_demos.py"),
        demos=config["demos"],
        greedy=config["experts"]["greedy"],
        networks=config["networks"],
        environment=TRAINING_ENVIRONMENT,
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
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/export_demos.py"
