"""Rule scores: final normalised scores per method (IQM, 95 % CI) and P(improvement).

Input: ``training`` (results/summary/training.csv). Params: ``roles``, ``methods`` (config
methods), ``claims`` (``statistic`` and ``bootstrap``).
"""

import pandas as pd

from auvpaper.eval.claims import thresholds_from_config
from auvpaper.io import redirect_output
from auvpaper.plots.scores import plot_scores
from auvpaper.roles import roles_from_config

with redirect_output(snakemake.log[0]):
    p = snakemake.params
    roles = roles_from_config(dict(p.roles), dict(p.methods), source="snakemake config")
    th = thresholds_from_config(p.claims)
    training = pd.read_csv(snakemake.input.training)
    methods = [m for m in p.methods if m in set(training.method)]
    for path in snakemake.output:
        plot_scores(training, roles, methods, path, th.bootstrap, th.statistic)
