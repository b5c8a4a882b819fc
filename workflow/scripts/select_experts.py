"""Rule select_experts: measure the snapshots, choose optimal and sub-optimal experts."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.rl.expert_selection import select

with job_config(snakemake) as config:
    choices = select(config, snakemake.input.snapshots,
                     snakemake.output.selection, snakemake.output.candidates)
    for choice in choices.values():
        print(choice)
