"""Rule draws_paper_sized_table: the mechanism's paper-sized draw of the nominal study and of each
draw side by side (``auvpaper.eval.paper_sized.side_by_side``; results/draws/paper_sized.csv and
.md).

Inputs: ``tables``: each draw's results/mechanism/more_seeds/paper_sized.csv, nominal first
(params.draws)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.eval.paper_sized import side_by_side, side_by_side_markdown
from auvpaper.io import write_csv, write_text
from auvpaper.pipeline.reads import job_config

with job_config(snakemake):
    names = list(snakemake.params.draws)
    tables = {n: pd.read_csv(t) for n, t in zip(names, snakemake.input.tables, strict=True)}
    frame = side_by_side(tables)
    write_csv(frame, snakemake.output.csv)
    write_text(snakemake.output.md, side_by_side_markdown(frame, names))
    print(Path(snakemake.output.md).read_text())
