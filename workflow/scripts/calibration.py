"""Rule calibration: steady speeds and turning circles -> CSV table and figure."""

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.plots.calibration import plot_calibration
from auvpaper.sim.calibration import calibrate, write_table

with redirect_output(snakemake.log[0]):
    config = from_dict(snakemake.config, source="snakemake config")
    cal = calibrate(config)
    write_table(cal, snakemake.output.table)
    plot_calibration(cal, snakemake.output.figure)
    for row in cal.rows():
        print(row)
