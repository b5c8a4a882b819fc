"""Rule layout_tables: per family the table (method x level, bootstrap CIs over seeds), the
leader's routes past the ring of each family with one, which method degrades less, and the
answer for the dense-closure family (``auvpaper.eval.layouts``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.eval.layouts import write_tables
from auvpaper.pipeline.reads import job_config

with job_config(snakemake) as config:
    rows = pd.concat([pd.read_csv(f) for f in snakemake.input.rows], ignore_index=True)
    outputs = {Path(f).stem: f for f in snakemake.output.tables}
    write_tables(config, rows, outputs, snakemake.output.degradation, snakemake.output.answer,
                 snakemake.output.answer_md, snakemake.output.routes)
    print(Path(snakemake.output.answer_md).read_text())
