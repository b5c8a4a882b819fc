"""Rule select_experts: measure the snapshots, choose optimal and sub-optimal experts."""

import torch

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.experts import select

with redirect_output(snakemake.log[0]):
    torch.set_num_threads(snakemake.threads)
    config = from_dict(snakemake.config, source="snakemake config")
    choices = select(config, snakemake.input.snapshots,
                     snakemake.output.selection, snakemake.output.candidates)
    for choice in choices.values():
        print(choice)
