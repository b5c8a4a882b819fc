"""Rules train_{method}_seeds*: one method with a group of seeds, trained together.

params.name: the method; output.curves[j]: run j's curve.csv in its run folder
(``auvpaper.pipeline.study.run_dir``; its other outputs beside it; the seed is read from that
folder, so regrouping the seeds changes no param); input.demos: the demonstration files of
the method's seeds (none for IPPO), among which each seed finds its expert replicate's
(``auvpaper.rl.runs.train_outputs``)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.rl.runs import train_outputs

with job_config(snakemake) as config:
    name = snakemake.params.name
    curves = train_outputs(config, name, snakemake.output.curves, snakemake.input.demos,
                           threads=snakemake.threads, inits=snakemake.input.inits)
    for s, curve in curves.items():
        tail = curve.tail(max(1, len(curve) // 10))[[f"return_{a}" for a in config.agents]]
        print(f"{name} seed {s}, last 10 %:", tail.mean().round(2).to_dict())
