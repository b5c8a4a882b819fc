"""Rule table3: success rates of MAGAIL and IPPO on the three tasks, beside the paper's."""

import pandas as pd

from auvpaper.io import redirect_output
from auvpaper.plots.tables import table3, write_table3

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    table = table3(pd.read_csv(snakemake.input.evaluation), list(snakemake.params.tasks))  # noqa: F821
    write_table3(table, snakemake.output.csv, snakemake.output.md)  # noqa: F821
    print(table)
