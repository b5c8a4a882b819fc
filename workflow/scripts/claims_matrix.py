"""Rule claims_matrix: each claim's verdict in the nominal study and every variant, Table 3 of
each study beside the paper's, the matrix figure, and the nominal claims table with each
verdict's robustness (results/variants/claims.csv).

Inputs: ``claims``, ``parts``, ``table3``, ``summary`` (the evaluation summary): one file per
study, nominal first (params.studies order). Params: ``studies`` (names), ``reasons`` (why each
study exists). Output ``differences``: each study's success rates against the nominal study's,
paired by seed (where a study is evaluated on tasks of its own, none)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.eval.matrix import claims_with_robustness, success_differences, verdict_matrix
from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import write_matrix, write_table3_studies
from auvpaper.plots.matrix import plot_matrix

with job_config(snakemake) as config:
    i, o, p = snakemake.input, snakemake.output, snakemake.params
    studies = list(p.studies)
    matrix = verdict_matrix({s: (pd.read_csv(c), pd.read_csv(q))
                             for s, c, q in zip(studies, i.claims, i.parts, strict=True)})
    differences = success_differences(
        {s: pd.read_csv(f) for s, f in zip(studies, i.summary, strict=True)},
        config.claims.bootstrap)
    write_csv(differences, o.differences)
    write_matrix(matrix, dict(zip(studies, p.reasons, strict=True)), o.csv, o.md, differences)
    write_table3_studies({s: pd.read_csv(t) for s, t in zip(studies, i.table3, strict=True)},
                         o.table3)
    plot_matrix(matrix, studies, o.figure)
    write_csv(claims_with_robustness(pd.read_csv(i.claims[0]), matrix, studies), o.claims)
    print(matrix[["claim", *[f"{s}_verdict" for s in studies], "robust"]].to_string())
