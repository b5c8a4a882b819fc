"""Rule claims: the paper's claims C1-C11 with our statistics and a computed verdict."""

import pandas as pd

from auvpaper.eval.claims import claims_markdown, claims_table
from auvpaper.io import redirect_output, write_csv, write_text

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    i = snakemake.input  # noqa: F821
    table = claims_table(*(pd.read_csv(p) for p in (i.training, i.evaluation, i.delays,
                                                     i.selection, i.table3)))
    write_csv(table, snakemake.output.csv, float_format=None)  # noqa: F821
    write_text(snakemake.output.md, claims_markdown(table))  # noqa: F821
    print(table[["claim", "verdict"]])
