"""Rule export_demos: roll out one selection and write its demonstrations to HDF5."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.rl.expert_selection import export, read_selection

with job_config(snakemake) as config:
    choice = read_selection(snakemake.input.selection)[snakemake.wildcards.selection]
    summary = export(config, snakemake.input.snapshots, choice, snakemake.output.demos)
    print(choice, summary)
