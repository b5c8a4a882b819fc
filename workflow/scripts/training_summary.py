"""Rule training_summary: results/summary/training.csv from every run's curve."""

from auvpaper.eval.summary import write_summary
from auvpaper.io import redirect_output

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    p = snakemake.params  # noqa: F821
    keys = [(m, s) for m in p.methods for s in p.seeds]
    curves = dict(zip(keys, snakemake.input.curves, strict=True))  # noqa: F821
    print(write_summary(curves, snakemake.input.selection, snakemake.output.summary))  # noqa: F821
