"""Rule methods_table: the methods beyond the paper's beside the paper's (docs/methods.md).

Input: ``evaluation`` and ``training``, the methods study's summaries (results/methods/...).
Params: ``methods`` (the study's, in order), ``new`` (those beyond the paper's). Config:
``evaluation.tasks``, ``claims.bootstrap``, ``formation``.
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.eval.methods_table import methods_table
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import write_methods_table

with job_config(snakemake) as config:
    tasks = list(config.evaluation.tasks)
    table = methods_table(pd.read_csv(snakemake.input.evaluation),
                          pd.read_csv(snakemake.input.training), list(snakemake.params.methods),
                          tasks, config.agents, config.claims.bootstrap)
    write_methods_table(table, list(snakemake.params.new), config.agents, tasks,
                        snakemake.output.csv, snakemake.output.md)
    print(table.to_string())
