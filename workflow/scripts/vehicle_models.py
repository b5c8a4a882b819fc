"""Rule vehicle_models: the planar and 6-DOF models in the same manoeuvres -> table, figure."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.calibration import plot_model_comparison
from auvpaper.sim.calibration import compare_models

with job_config(snakemake) as config:
    rows, traces = compare_models(config)
    write_csv(pd.DataFrame(rows), snakemake.output.table)
    plot_model_comparison(rows, traces, config.sim.dt, snakemake.output.figure)
    print(pd.DataFrame(rows).to_string())
