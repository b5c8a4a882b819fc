"""Rule fig08: learning curves (paper panels) and the extra methods' figure."""

import pandas as pd

from auvpaper.io import redirect_output
from auvpaper.plots.learning_curves import plot_learning_curves

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    p = snakemake.params  # noqa: F821
    keys = [(m, s) for m in p.methods for s in p.seeds]
    curves = {k: pd.read_csv(f) for k, f in zip(keys, snakemake.input.curves, strict=True)}  # noqa: F821
    selection = pd.read_csv(snakemake.input.selection)  # noqa: F821
    out = snakemake.output  # noqa: F821
    paper = [m for m in ("magail_optimal", "magail_suboptimal", "ippo") if m in p.methods]
    for path in (out.png, out.pdf):
        plot_learning_curves(curves, selection, paper, path)
    extra = [m for m in ("magail_optimal", "magail_uniform", "ippo_tuned") if m in p.methods]
    bc = {"bc": pd.concat([c.tail(max(1, len(c) // 10)) for (m, _), c in curves.items()
                           if m == "bc"])} if "bc" in p.methods else {}
    for path in (out.extra_png, out.extra_pdf):
        plot_learning_curves(curves, selection, extra, path, lines=bc,
                             title="Beyond the paper: uniform expert sampling, tuned IPPO, BC")
