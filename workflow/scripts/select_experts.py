"""Rule select_experts: measure the snapshots, choose optimal and sub-optimal experts."""

import torch

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.experts import select

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    torch.set_num_threads(snakemake.threads)  # noqa: F821
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    choices = select(config, snakemake.input.snapshots,  # noqa: F821
                     snakemake.output.selection, snakemake.output.candidates)  # noqa: F821
    for choice in choices.values():
        print(choice)
