"""Rule claims: the paper's claims C1-C11 with intervals, verdicts and the replication check.

Inputs: ``training`` (results/summary/training.csv), ``evaluation`` (results/eval/summary.csv),
``delays`` (results/delay/episodes.csv), ``selections`` (every expert replicate's
selection.csv, in ``params.expert_seeds`` order), ``experts`` (results/summary/experts.csv, the
replicates' spread, shown in the markdown). Params: ``roles``, ``methods``, ``claims``
(config sections), ``expert_seeds`` (experts.seeds), ``delay_method`` (delay_sweep.method).
Outputs: ``csv`` (one row per claim), ``md``, ``parts`` (one row per claim part and subset).
"""

import pandas as pd

from auvpaper.eval.claims import CLAIMS, thresholds_from_config
from auvpaper.eval.verdicts import Study, claims_tables
from auvpaper.io import redirect_output, write_csv, write_text
from auvpaper.plots.tables import claims_markdown
from auvpaper.roles import roles_from_config

with redirect_output(snakemake.log[0]):
    i, p, out = snakemake.input, snakemake.params, snakemake.output
    roles = roles_from_config(dict(p.roles), dict(p.methods), source="snakemake config")
    thresholds = thresholds_from_config(p.claims)
    selections = {int(k): pd.read_csv(f)
                  for k, f in zip(p.expert_seeds, i.selections, strict=True)}
    demos = {m: v["demos"] for m, v in p.methods.items() if v.get("demos")}
    study = Study(pd.read_csv(i.training), pd.read_csv(i.evaluation), pd.read_csv(i.delays),
                  selections, roles, demos, p.delay_method, thresholds)
    table, parts = claims_tables(CLAIMS, study)
    for frame, path in ((table, out.csv), (parts, out.parts)):
        write_csv(frame, path)
    write_text(out.md, claims_markdown(table, thresholds, pd.read_csv(i.experts)))
    print(table[["claim", "verdict", "verdict_first_half", "verdict_second_half", "stable",
                 "replicates_agree"]])
