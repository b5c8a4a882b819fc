"""Rule benchmarks_table: wall time and peak memory of every benchmarked job, and per rule."""

from auvpaper.bench import benchmark_tables
from auvpaper.pipeline.reads import job_config

with job_config(snakemake):
    jobs, rules = benchmark_tables("benchmarks", snakemake.output.jobs,
                                   snakemake.output.rules)
    print(rules.to_string())
