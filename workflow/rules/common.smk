# Helpers shared by all the workflow files. The configuration is validated twice on purpose
# (against the JSON schema by Snakemake's validate in the Snakefile, and by the package's loader,
# which adds the cross-field checks and builds the dataclasses every script uses).

from auvpaper.config import from_dict

CONFIG = from_dict(config, source="snakemake config (config.yaml + --configfile)")
TASKS = list(config["tasks"])
METHODS = list(config["methods"])
SEEDS = list(config["runs"]["seeds"])
EVAL_TASKS = list(config["evaluation"]["tasks"])

# The config sections that define the environment (vehicle, world, tasks, rewards, what the
# policies see). Every rule that rolls the environment out takes them as params, so editing one
# of them in config.yaml reruns it (Snakemake's params rerun trigger).
ENVIRONMENT = {
    key: config[key]
    for key in ("sim", "vehicle", "current", "sensors", "world", "tasks", "actions", "rewards",
                "termination", "tracking_error", "observation_scale")
}


# Every artifact the pipeline produces so far (rule all).
FINAL_OUTPUTS = [
    "results/calibration/vehicle.csv",
    "figures/vehicle_calibration.png",
    "figures/scenarios.png",
    "results/experts/selection.csv",
    "results/demos/optimal.h5",
    "results/demos/suboptimal.h5",
    "results/summary/training.csv",
    "results/eval/summary.csv",
    "figures/fig08.png",
    "figures/fig08_extra.png",
    "results/table3.csv",
    "figures/fig14.png",
    "results/claims.csv",
    "figures/fig09.png",
    "figures/fig12.png",
    "results/benchmarks.csv",
]


def demos_for(wildcards):
    """The demonstration file a method learns from (none for IPPO)."""
    demos = config["methods"][wildcards.method].get("demos")
    return [f"results/demos/{demos}.h5"] if demos else []
