"""Rule delay_sweep: MAGAIL-optimal final policies with delayed leader positions."""

import torch

from auvpaper.config import from_dict
from auvpaper.eval.delay import TABLES, delay_sweep
from auvpaper.io import redirect_output
from auvpaper.rl.policy import load_policy
from auvpaper.study import run_of

with redirect_output(snakemake.log[0]):
    torch.set_num_threads(snakemake.threads)
    config = from_dict(snakemake.config, source="snakemake config")
    models = {run_of(f)[1]: load_policy(config, f) for f in snakemake.input.finals}
    outputs = {name: getattr(snakemake.output, name) for name in TABLES}
    frames = delay_sweep(config, models, outputs)
    print(frames["episodes"].groupby("delay_s")[["success", "mean_tracking_error"]].mean())
