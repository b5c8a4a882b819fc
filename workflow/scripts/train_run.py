"""Rule train_run: one method with one seed."""

from pathlib import Path

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.runs import run_method

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    wc = snakemake.wildcards  # noqa: F821
    demos = snakemake.input.demos[0] if snakemake.input.demos else None  # noqa: F821
    curve = run_method(config, wc.method, int(wc.seed), Path(snakemake.output.curve).parent,  # noqa: F821
                       demos_path=demos, threads=snakemake.threads)  # noqa: F821
    print(curve.tail(max(1, len(curve) // 10))[["return_leader", "return_follower"]].mean())
