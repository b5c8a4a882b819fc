"""Rule mechanism_table: per hypothesis level, MAGAIL-optimal's and IPPO's dense-closure success,
their gap with its two-level CI and whether the level reproduces the paper's pattern; every
method's per-level means (``auvpaper.eval.mechanism``), and the figure."""

from pathlib import Path

import pandas as pd

from auvpaper.eval.mechanism import write_tables
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.mechanism import plot_mechanism

with job_config(snakemake) as config:
    rows = pd.concat([pd.read_csv(f) for f in snakemake.input.rows], ignore_index=True)
    o = snakemake.output
    table = write_tables(config, rows, o.table, o.table_md, o.methods)
    plot_mechanism(config, table, o.png)
    print(Path(o.table_md).read_text())
