"""Rule benchmarks_table: wall time and peak memory of every benchmarked job, and per rule."""

from auvpaper.bench import benchmark_tables
from auvpaper.io import redirect_output

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    jobs, rules = benchmark_tables("benchmarks", snakemake.output.jobs,  # noqa: F821
                                   snakemake.output.rules)  # noqa: F821
    print(rules.to_string())
