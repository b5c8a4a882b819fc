"""Rule evaluation_summary: every metrics table in one (results/eval/summary.csv)."""

import pandas as pd

from auvpaper.io import redirect_output, write_csv

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    paths = list(snakemake.input.runs) + [snakemake.input.expert]  # noqa: F821
    frame = pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)
    write_csv(frame, snakemake.output.summary)  # noqa: F821
    print(frame.groupby(["method", "task"])["success_rate"].mean())
