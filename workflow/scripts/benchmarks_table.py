"""Rule benchmarks_table: wall time and peak memory of every benchmarked job, and per rule."""

from auvpaper.bench import benchmark_tables
from auvpaper.io import redirect_output

with redirect_output(snakemake.log[0]):
    jobs, rules = benchmark_tables("benchmarks", snakemake.output.jobs,
                                   snakemake.output.rules)
    print(rules.to_string())
