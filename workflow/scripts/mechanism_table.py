"""Rule mechanism_table: per hypothesis level, MAGAIL-optimal's and IPPO's dense-closure success,
their gap with its two-level CI and whether the level reproduces the paper's pattern; every
method's per-level means (``auvpaper.eval.mechanism``), the figure, and the claims of the
nominal study and of each retrained level's study side by side (params.studies, nominal first;
``auvpaper.eval.matrix``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.eval.matrix import verdict_matrix
from auvpaper.eval.mechanism import write_tables
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import write_matrix
from auvpaper.plots.mechanism import plot_mechanism

with job_config(snakemake) as config:
    i, o, p = snakemake.input, snakemake.output, snakemake.params
    rows = pd.concat([pd.read_csv(f) for f in i.rows], ignore_index=True)
    table = write_tables(config, rows, o.table, o.table_md, o.methods)
    plot_mechanism(config, table, o.png)
    studies = list(p.studies)
    matrix = verdict_matrix({s: (pd.read_csv(c), pd.read_csv(q))
                             for s, c, q in zip(studies, i.claims, i.parts, strict=True)})
    write_matrix(matrix, dict(zip(studies, p.reasons, strict=True)), o.claims, o.claims_md)
    print(Path(o.table_md).read_text())
    print(Path(o.claims_md).read_text())
