"""Rule layout_family: every final policy (input.finals, each in its run folder
``auvpaper.pipeline.study.run_dir``, which names its method and seed) on every generated layout of
the wildcard family (``auvpaper.eval.layouts``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.layouts import evaluate_family
from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of
from auvpaper.rl.policy import load_actors

with job_config(snakemake) as config:
    policies = {run_of(f): load_actors(config, f) for f in snakemake.input.finals}
    rows = evaluate_family(config, snakemake.wildcards.family, policies,
                           examples=snakemake.output.examples)
    write_csv(rows, snakemake.output.csv)
    print(rows.groupby(["value", "method"]).success_rate.mean().unstack())
