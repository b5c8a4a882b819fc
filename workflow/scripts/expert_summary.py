"""Rule expert_summary: the expert replicates' spread (results/summary/experts.csv).

Inputs: ``selections`` (every replicate's selection.csv) and ``metrics`` (its evaluation
metrics.csv), both in experts.seeds order."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.expert_summary import write_expert_table
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    i, seeds = snakemake.input, config.experts.seeds
    table = write_expert_table(dict(zip(seeds, i.selections, strict=True)),
                               dict(zip(seeds, i.metrics, strict=True)),
                               snakemake.output.csv, config.agents)
    print(table.to_string())
