# Simulator checks: vehicle calibration and the task layouts.


rule calibration:
    output:
        table="results/calibration/vehicle.csv",
        figure=report(
            "figures/vehicle_calibration.png",
            caption="../report/vehicle_calibration.rst",
            category="Simulator",
        ),
    params:
        # the config sections the result depends on (a change reruns the rule)
        sim=config["sim"],
        vehicle=config["vehicle"],
        actions=config["actions"],
        calibration=config["calibration"],
    log:
        "logs/calibration.log",
    benchmark:
        "benchmarks/calibration.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/calibration.py"


rule scenarios:
    output:
        figure=report(
            "figures/scenarios.png",
            caption="../report/scenarios.rst",
            category="Simulator",
        ),
    params:
        tasks=TASKS,
        layouts=config["tasks"],
        world=config["world"],
    log:
        "logs/scenarios.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/scenarios.py"
