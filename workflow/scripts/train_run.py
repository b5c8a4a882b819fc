"""Rules train_{method}_seeds*: one method with a group of seeds, trained together.

params.name: the method; params.seeds: the group's seeds; output.curves[j]: run j's curve.csv
(its other outputs beside it); input.demos: the demonstration file of each seed, in seed order
(none for IPPO)."""

from pathlib import Path

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.runs import run_group

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    p = snakemake.params  # noqa: F821
    seeds = list(p.seeds)
    demos = list(snakemake.input.demos) or None  # noqa: F821
    out_dirs = [Path(c).parent for c in snakemake.output.curves]  # noqa: F821
    curves = run_group(config, p.name, seeds, out_dirs, demos, threads=snakemake.threads)  # noqa: F821
    for s, curve in zip(seeds, curves, strict=True):
        tail = curve.tail(max(1, len(curve) // 10))[["return_leader", "return_follower"]]
        print(f"{p.name} seed {s}, last 10 %:", tail.mean().round(2).to_dict())
