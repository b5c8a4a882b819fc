"""Rule scores: final normalised scores per method (IQM, 95 % CI) and P(improvement).

Input: ``training`` (results/summary/training.csv). Config: ``roles``, ``methods``, ``claims``
(``statistic`` and ``bootstrap``).
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.scores import plot_scores

with job_config(snakemake) as config:
    claims = config.claims
    training = pd.read_csv(snakemake.input.training)
    methods = [m for m in config.methods if m in set(training.method)]
    for path in snakemake.output:
        plot_scores(training, config.roles, methods, path, claims.bootstrap, claims.statistic)
