"""Rule fig08: learning curves (paper panels) and the extra methods' figure (per-seed lines).

Inputs: ``curves`` (curve.csv of every (method, seed), ``params.methods`` x ``params.seeds``
order), ``selections`` (every expert replicate's selection.csv). Params: ``methods`` (method
names), ``seeds``, ``roles``, ``method_settings`` (config methods, to check the roles),
``claims`` (its ``bootstrap`` settings).
"""

import pandas as pd

from auvpaper.eval.claims import thresholds_from_config
from auvpaper.io import redirect_output
from auvpaper.plots.learning_curves import plot_learning_curves
from auvpaper.roles import roles_from_config

with redirect_output(snakemake.log[0]):
    p, i, out = snakemake.params, snakemake.input, snakemake.output
    roles = roles_from_config(dict(p.roles), dict(p.method_settings), source="snakemake config")
    settings = thresholds_from_config(p.claims).bootstrap
    keys = [(m, s) for m in p.methods for s in p.seeds]
    curves = {k: pd.read_csv(f) for k, f in zip(keys, i.curves, strict=True)}
    selections = dict(enumerate(pd.read_csv(f) for f in i.selections))
    for path in (out.png, out.pdf):
        plot_learning_curves(curves, selections, roles.paper_methods(), path, settings=settings)
    finals = [roles.cloning] if roles.cloning else []
    for path in (out.extra_png, out.extra_pdf):
        plot_learning_curves(curves, selections, roles.extra_methods(), path, finals=finals,
                             per_seed=True, settings=settings,
                             title="Beyond the paper: uniform expert sampling, tuned IPPO, BC")
