"""Rule table3: success rates of MAGAIL and IPPO on the three tasks with CIs, beside the paper's.

Input: ``evaluation`` (results/eval/summary.csv). Config: ``evaluation.tasks``, ``roles``,
``claims.bootstrap``.
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.config import is_plugin
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import table3, write_table3

with job_config(snakemake) as config:
    plugins = tuple(m for m, spec in config.methods.items() if is_plugin(spec.kind))
    table = table3(pd.read_csv(snakemake.input.evaluation), list(config.evaluation.tasks),
                   config.roles, config.claims.bootstrap, plugins)
    write_table3(table, snakemake.output.csv, snakemake.output.md)
    print(table)
