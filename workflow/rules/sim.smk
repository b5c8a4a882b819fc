# Simulator checks: vehicle calibration and the task layouts.


rule calibration:
    """The vehicle's steady speeds and turning circles per action
    (results/calibration/vehicle.csv, figures/vehicle_calibration.png)."""
    output:
        table="results/calibration/vehicle.csv",
        figure=report(
            "figures/vehicle_calibration.png",
            caption="../report/vehicle_calibration.rst",
            category="Simulator",
        ),
    params:
        code=script_code("calibration.py"),
        reads=job_reads("calibration"),
    log:
        "logs/calibration.log",
    benchmark:
        "benchmarks/calibration.tsv"
    threads: 1
    resources:
        # measured: 298 MB peak, 6-14 s (docs/cluster.md)
        mem_mb=600,
        runtime=5,
    script:
        "../scripts/calibration.py"


rule scenarios:
    """The three evaluation tasks' layouts, drawn (figures/scenarios.png, the paper's Fig 7)."""
    output:
        figure=report(
            "figures/scenarios.png",
            caption="../report/scenarios.rst",
            category="Simulator",
        ),
    params:
        code=script_code("scenarios.py"),
        reads=job_reads("scenarios"),
    log:
        "logs/scenarios.log",
    threads: 1
    resources:
        # measured: 130 MB peak, 2 s
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/scenarios.py"


rule vehicle_models:  # the 6-DOF model beside the planar one (docs/vehicle.md); target six_dof
    """The planar and the 6-DOF vehicle model side by side: their calibration manoeuvres and
    checks."""
    output:
        table="results/calibration/six_dof.csv",
        figure=report(
            "figures/vehicle_six_dof.png",
            caption="../report/vehicle_six_dof.rst",
            category="Simulator",
        ),
    params:
        code=script_code("vehicle_models.py"),
        reads=job_reads("vehicle_models"),
    log:
        "logs/vehicle_models.log",
    benchmark:
        "results/calibration/benchmarks/vehicle_models.tsv"
    threads: 1
    resources:
        mem_mb=600,
        runtime=5,
    script:
        "../scripts/vehicle_models.py"
