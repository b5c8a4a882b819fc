"""Rule evaluation_summary: every metrics table in one (results/eval/summary.csv)."""

import pandas as pd

from auvpaper.io import atomic_path, redirect_output

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    paths = list(snakemake.input.runs) + [snakemake.input.expert]  # noqa: F821
    frame = pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)
    with atomic_path(snakemake.output.summary) as tmp:  # noqa: F821
        frame.to_csv(tmp, index=False, float_format="%.6g")
    print(frame.groupby(["method", "task"])["success_rate"].mean())
