"""Rule column_length: every final one-follower policy (input.finals, each in its run folder
``auvpaper.pipeline.study.run_dir``) in a column of wildcard n followers, the follower network
copied to every position (``auvpaper.eval.columns``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.columns import evaluate_column
from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of
from auvpaper.rl.policy import load_actors

with job_config(snakemake) as config:
    policies = {run_of(f): load_actors(config, f) for f in snakemake.input.finals}
    rows = evaluate_column(config, int(snakemake.wildcards.n), policies,
                           examples=snakemake.output.examples)
    write_csv(rows, snakemake.output.csv)
    print(rows.groupby(["method", "position"]).mean_tracking_error.mean().unstack())
