"""Rule delay_sweep: MAGAIL-optimal final policies with delayed leader positions."""

import torch

from auvpaper.config import from_dict
from auvpaper.eval.delay import TABLES, delay_sweep
from auvpaper.io import redirect_output
from auvpaper.rl.policy import load_policy

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    torch.set_num_threads(snakemake.threads)  # noqa: F821
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    models = {s: load_policy(config, f) for s, f in zip(snakemake.params.seeds,  # noqa: F821
                                                        snakemake.input.finals, strict=True)}  # noqa: F821
    outputs = {name: getattr(snakemake.output, name) for name in TABLES}  # noqa: F821
    frames = delay_sweep(config, models, outputs)
    print(frames["episodes"].groupby("delay_s")[["success", "mean_tracking_error"]].mean())
