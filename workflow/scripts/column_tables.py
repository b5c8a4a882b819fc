"""Rule column_tables: per method, column length, position and task the mean over seeds with
its bootstrap CI, and the tracking error's slope down the column (``auvpaper.eval.columns``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.eval.columns import write_tables
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    rows = pd.concat([pd.read_csv(f) for f in snakemake.input.lengths], ignore_index=True)
    table, slopes = write_tables(config, rows, snakemake.output.table, snakemake.output.slopes)
    print(table[table.task == "all"].to_string())
    print(slopes.to_string())
