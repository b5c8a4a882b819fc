"""Rule evaluation_summary: every metrics table in one (results/eval/summary.csv), with the
expert replicate each run learnt from (``auvpaper.eval.evaluate.write_evaluation_summary``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.evaluate import write_evaluation_summary
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    metrics = [*snakemake.input.runs, *snakemake.input.experts]
    frame = write_evaluation_summary(config, metrics, snakemake.output.summary)
    print(frame.groupby(["method", "task"])["success_rate"].mean())
