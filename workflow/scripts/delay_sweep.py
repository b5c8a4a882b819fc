"""Rule delay_sweep: MAGAIL-optimal final policies with delayed leader positions."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.delay import TABLES, delay_sweep
from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of
from auvpaper.rl.policy import load_actors

with job_config(snakemake) as config:
    models = {run_of(f)[1]: load_actors(config, f) for f in snakemake.input.finals}
    outputs = {name: getattr(snakemake.output, name) for name in TABLES}
    frames = delay_sweep(config, models, outputs)
    print(frames["episodes"].groupby("delay_s")[["success", "mean_tracking_error"]].mean())
