"""Rule draws_table: the nominal study and its draws side by side (auvpaper.eval.draws), with
the CPU the draws ran on (results/draws/table.csv and .md).

Inputs: ``table3``, ``claims``, ``parts``: one file per draw, nominal first (params.draws)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.eval.draws import compare_draws
from auvpaper.pipeline.provenance import cpu_name
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import write_draws

with job_config(snakemake):
    i, o, names = snakemake.input, snakemake.output, list(snakemake.params.draws)
    tables = {n: pd.read_csv(t) for n, t in zip(names, i.table3, strict=True)}
    claims = {n: (pd.read_csv(c), pd.read_csv(p))
              for n, c, p in zip(names, i.claims, i.parts, strict=True)}
    table = compare_draws(tables, claims)
    write_draws(table, {n: t.seeds.iloc[0] for n, t in tables.items()}, cpu_name(), o.csv, o.md)
    print(table[["kind", "item", "points_inside", "overlap"]].to_string())
