"""Rule fig08: learning curves (paper panels) and the extra methods' figure (per-seed lines).

Inputs: ``curves`` (curve.csv of every run, each in its run folder, which names its method and
seed), ``selections`` (every expert replicate's selection.csv). Config: ``roles``,
``claims.bootstrap``.
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of, run_replicates
from auvpaper.plots.learning_curves import plot_learning_curves

with job_config(snakemake) as config:
    i, out = snakemake.input, snakemake.output
    roles, settings = config.roles, config.claims.bootstrap
    curves = {run_of(f): pd.read_csv(f) for f in i.curves}

    def replicates(method, seeds):
        return run_replicates(config, method, seeds)

    selections = dict(enumerate(pd.read_csv(f) for f in i.selections))
    for path in (out.png, out.pdf):
        plot_learning_curves(curves, selections, roles.paper_methods(), path, settings=settings,
                             agents=config.agents, replicates=replicates)
    finals = [roles.cloning] if roles.cloning else []
    for path in (out.extra_png, out.extra_pdf):
        plot_learning_curves(curves, selections, roles.extra_methods(), path, finals=finals,
                             per_seed=True, settings=settings, agents=config.agents,
                             replicates=replicates,
                             title="Beyond the paper: uniform expert sampling, tuned IPPO, BC")
