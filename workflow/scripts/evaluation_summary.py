"""Rule evaluation_summary: every metrics table in one (results/eval/summary.csv).

Adds ``expert``: the expert replicate a run learnt from (``auvpaper.study.expert_of``; empty for
IPPO, which has none); the experts' own rows have method ``expert`` and seed = replicate."""

import pandas as pd

from auvpaper.io import atomic_path, redirect_output
from auvpaper.study import expert_of

IMITATION_KINDS = ("magail", "bc")

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    p = snakemake.params  # noqa: F821
    paths = list(snakemake.input.runs) + list(snakemake.input.experts)  # noqa: F821
    frame = pd.concat([pd.read_csv(f) for f in paths], ignore_index=True)

    def replicate(row):
        if row.method == "expert":
            return int(row.seed)
        kind = p.methods[row.method]["kind"]
        return expert_of(int(row.seed), p.expert_seeds) if kind in IMITATION_KINDS else None

    frame["expert"] = pd.array([replicate(r) for r in frame.itertuples()], dtype="Int64")
    with atomic_path(snakemake.output.summary) as tmp:  # noqa: F821
        frame.to_csv(tmp, index=False, float_format="%.6g")
    print(frame.groupby(["method", "task"])["success_rate"].mean())
