"""Rule mechanism_paper_sized: hypothesis 1, the draw at the paper's size. Every seed of IPPO
and MAGAIL-optimal in the dense closure (input.rows: the nominal level's rows and the more
seeds'), the experts' own success (input.evaluation), and the paper-sized studies drawn from
them (``auvpaper.eval.paper_sized``), with the per-seed figure; with the ``greedy`` level
(input.greedy: its rows of the study's seeds and of the more seeds) the same draw under greedy
actions."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

import pandas as pd

from auvpaper.eval.paper_sized import write_tables
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.mechanism import plot_seeds

with job_config(snakemake) as config:
    i, o = snakemake.input, snakemake.output
    rows = pd.concat([pd.read_csv(f) for f in i.rows], ignore_index=True)
    greedy = pd.concat([pd.read_csv(f) for f in i.greedy], ignore_index=True) if i.greedy else None
    seeds, _ = write_tables(config, rows, pd.read_csv(i.evaluation), o.seeds, o.table, o.md,
                            greedy)
    plot_seeds(config, seeds, o.png)
    print(Path(o.md).read_text())
