"""Rule claims_matrix: each claim's verdict in the nominal study and every variant, Table 3 of
each study beside the paper's, the matrix figure, and the nominal claims table with each
verdict's robustness (results/variants/claims.csv).

Inputs: ``claims``, ``parts``, ``table3``: one file per study, nominal first (params.studies
order). Params: ``studies`` (names), ``reasons`` (why each study exists)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.eval.matrix import claims_with_robustness, verdict_matrix
from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import write_matrix, write_table3_studies
from auvpaper.plots.matrix import plot_matrix

with job_config(snakemake):
    i, o, p = snakemake.input, snakemake.output, snakemake.params
    studies = list(p.studies)
    matrix = verdict_matrix({s: (pd.read_csv(c), pd.read_csv(q))
                             for s, c, q in zip(studies, i.claims, i.parts, strict=True)})
    write_matrix(matrix, dict(zip(studies, p.reasons, strict=True)), o.csv, o.md)
    write_table3_studies({s: pd.read_csv(t) for s, t in zip(studies, i.table3, strict=True)},
                         o.table3)
    plot_matrix(matrix, studies, o.figure)
    write_csv(claims_with_robustness(pd.read_csv(i.claims[0]), matrix, studies), o.claims)
    print(matrix[["claim", *[f"{s}_verdict" for s in studies], "robust"]].to_string())
