"""Rule robustness_tables: a table per sweep (method x task x value, bootstrap CIs over seeds),
the summary (per method and sweep: nominal, mean and worst case) and which method degrades less
per sweep (MAGAIL against the IPPO baselines), from the world tables."""

from pathlib import Path

import pandas as pd

from auvpaper.config import from_dict
from auvpaper.eval.robustness import degradation, write_tables
from auvpaper.io import redirect_output, write_csv

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    worlds = {Path(f).stem: pd.read_csv(f) for f in snakemake.input.worlds}  # noqa: F821
    outputs = {Path(f).stem: f for f in snakemake.output.tables}  # noqa: F821
    write_tables(config, worlds, outputs, snakemake.output.summary)  # noqa: F821
    print(pd.read_csv(snakemake.output.summary).to_string())  # noqa: F821
    degrades = degradation(config, worlds)
    write_csv(degrades, snakemake.output.degradation)  # noqa: F821
    print(degrades.to_string())
