"""Rule fig_methods: the learning curves of the methods beyond the paper's beside the paper's
IPPO and MAGAIL with optimal demonstrations (docs/methods.md).

Inputs: ``curves`` (curve.csv of every run shown, each in its run folder), ``selections`` (every
expert replicate's selection.csv), ``training`` (the methods study's training summary, which
names each run's expert replicate). Params: ``methods`` (shown, in order), ``new`` (those
beyond the paper's, named in the title). Config:
``claims.bootstrap``, ``formation``.
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import numpy as np
import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of
from auvpaper.plots.learning_curves import plot_learning_curves
from auvpaper.plots.style import method_label

with job_config(snakemake) as config:
    i, out = snakemake.input, snakemake.output
    curves = {run_of(f): pd.read_csv(f) for f in i.curves}
    expert = (pd.read_csv(i.training).drop_duplicates(["method", "seed"])
              .set_index(["method", "seed"]).expert)

    def replicates(method, seeds):
        return np.array([expert.get((method, int(s)), np.nan) for s in seeds], dtype=float)

    selections = dict(enumerate(pd.read_csv(f) for f in i.selections))
    for path in (out.png, out.pdf):
        plot_learning_curves(curves, selections, list(snakemake.params.methods), path,
                             settings=config.claims.bootstrap, agents=config.agents,
                             replicates=replicates,
                             title="Beyond the paper: " + " and ".join(
                                 method_label(m) for m in snakemake.params.new))
