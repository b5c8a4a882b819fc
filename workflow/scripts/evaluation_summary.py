"""Rule evaluation_summary: every metrics table in one (results/eval/summary.csv).

Adds ``expert``: the expert replicate a run learnt from (``auvpaper.study.expert_of``; empty for
IPPO, which has none); the experts' own rows have method ``expert`` and seed = replicate."""

import pandas as pd

from auvpaper.io import redirect_output, write_csv
from auvpaper.study import expert_of

IMITATION_KINDS = ("magail", "bc")

with redirect_output(snakemake.log[0]):
    p = snakemake.params
    paths = list(snakemake.input.runs) + list(snakemake.input.experts)
    frame = pd.concat([pd.read_csv(f) for f in paths], ignore_index=True)

    def replicate(row):
        if row.method == "expert":
            return int(row.seed)
        kind = p.methods[row.method]["kind"]
        return expert_of(int(row.seed), p.expert_seeds) if kind in IMITATION_KINDS else None

    frame["expert"] = pd.array([replicate(r) for r in frame.itertuples()], dtype="Int64")
    write_csv(frame, snakemake.output.summary)
    print(frame.groupby(["method", "task"])["success_rate"].mean())
