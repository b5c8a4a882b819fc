"""Rule scenarios: the task layouts to scale -> figure."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.scenarios import plot_scenarios

with job_config(snakemake) as config:
    plot_scenarios(config, list(config.tasks), snakemake.output.figure)
    print("drew", list(config.tasks))
