"""Rule benchmarks_table: wall time and peak memory of every benchmarked job, and per rule."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.bench import benchmark_tables
from auvpaper.pipeline.reads import job_config

with job_config(snakemake):
    jobs, rules = benchmark_tables("benchmarks", snakemake.output.jobs,
                                   snakemake.output.rules)
    print(rules.to_string())
