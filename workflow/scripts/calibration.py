"""Rule calibration: steady speeds and turning circles -> CSV table and figure."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.calibration import plot_calibration
from auvpaper.sim.calibration import calibrate, write_table

with job_config(snakemake) as config:
    cal = calibrate(config)
    write_table(cal, snakemake.output.table)
    plot_calibration(cal, snakemake.output.figure)
    for row in cal.rows():
        print(row)
