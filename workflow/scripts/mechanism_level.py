"""Rule mechanism_level: every final policy (input.finals, each in its run folder, which names
its method and seed) in the dense closure under one hypothesis level (wildcard level;
``auvpaper.eval.mechanism``)."""

import torch

from auvpaper.config import from_dict
from auvpaper.eval.mechanism import run_levels
from auvpaper.io import redirect_output
from auvpaper.rl.policy import load_policy
from auvpaper.study import run_of

with redirect_output(snakemake.log[0]):
    torch.set_num_threads(snakemake.threads)
    config = from_dict(snakemake.config, source="snakemake config")
    policies = {run_of(f): load_policy(config, f) for f in snakemake.input.finals}
    frame = run_levels(config, policies, snakemake.output.csv, [snakemake.wildcards.level])
    print(frame.groupby("method").success_rate.mean())
