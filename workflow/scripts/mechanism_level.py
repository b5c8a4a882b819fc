"""Rule mechanism_level: every final policy (input.finals, each in its run folder, which names
its method and seed) in the dense closure under one hypothesis level (wildcard level;
``auvpaper.eval.mechanism``)."""

import torch

from auvpaper.eval.mechanism import run_levels
from auvpaper.pipeline.reads import job_config
from auvpaper.rl.policy import load_policy
from auvpaper.study import run_of

with job_config(snakemake) as config:
    torch.set_num_threads(snakemake.threads)
    policies = {run_of(f): load_policy(config, f) for f in snakemake.input.finals}
    frame = run_levels(config, policies, snakemake.output.csv, [snakemake.wildcards.level])
    print(frame.groupby("method").success_rate.mean())
