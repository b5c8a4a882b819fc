"""Rule training_summary: results/summary/training.csv from every run's curve.

Inputs: ``curves`` (curve.csv of every run, each in its run folder), ``selections``
(selection.csv of every expert replicate, in experts.seeds order); the package's
``auvpaper.eval.summary.write_training_summary`` says how runs are normalised."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.summary import write_training_summary
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    i = snakemake.input
    print(write_training_summary(config, i.curves, i.selections, snakemake.output.summary))
