"""Rule table3: success rates of MAGAIL and IPPO on the three tasks with CIs, beside the paper's.

Input: ``evaluation`` (results/eval/summary.csv). Params: ``tasks`` (evaluation.tasks),
``roles``, ``methods`` (config methods), ``claims`` (its ``bootstrap`` settings).
"""

import pandas as pd

from auvpaper.eval.claims import thresholds_from_config
from auvpaper.io import redirect_output
from auvpaper.plots.tables import table3, write_table3
from auvpaper.roles import roles_from_config

with redirect_output(snakemake.log[0]):
    p = snakemake.params
    roles = roles_from_config(dict(p.roles), dict(p.methods), source="snakemake config")
    settings = thresholds_from_config(p.claims).bootstrap
    table = table3(pd.read_csv(snakemake.input.evaluation), list(p.tasks), roles, settings)
    write_table3(table, snakemake.output.csv, snakemake.output.md)
    print(table)
