"""Rule training_summary: results/summary/training.csv from every run's curve.

Inputs and params the rule gives:
- ``input.curves``: curve.csv of every (method, seed), in the order of ``params.methods`` x
  ``params.seeds`` (method-major, as ``expand`` writes them);
- ``input.selections``: selection.csv of every expert replicate, in ``params.expert_seeds``
  order (``experts.seeds``);
- ``params.methods``: config ``methods`` (name -> settings; ``kind`` says whether a run imitates
  an expert: magail and bc do, ippo does not), ``params.seeds``: ``runs.seeds``,
  ``params.expert_seeds``: ``experts.seeds``.
A run's replicate is ``auvpaper.study.expert_of(seed, expert_seeds)``.
"""

from auvpaper.eval.summary import write_summary
from auvpaper.io import redirect_output
from auvpaper.study import expert_of

IMITATION_KINDS = ("magail", "bc")

with redirect_output(snakemake.log[0]):
    p, i = snakemake.params, snakemake.input
    expert_seeds = list(p.expert_seeds)
    selections = dict(zip(expert_seeds, i.selections, strict=True))
    methods = p.methods
    keys = [(m, s) for m in p.methods for s in p.seeds]
    curves = dict(zip(keys, i.curves, strict=True))
    replicate = {(m, s): expert_of(s, expert_seeds) if methods[m]["kind"] in IMITATION_KINDS
                 else None for m, s in keys}
    print(write_summary(curves, selections, replicate, snakemake.output.summary))
