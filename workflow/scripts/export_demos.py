"""Rule export_demos: roll out one selection and write its demonstrations to HDF5."""

import torch

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.experts import export, read_selection

with redirect_output(snakemake.log[0]):
    torch.set_num_threads(snakemake.threads)
    config = from_dict(snakemake.config, source="snakemake config")
    choice = read_selection(snakemake.input.selection)[snakemake.wildcards.selection]
    summary = export(config, snakemake.input.snapshots, choice, snakemake.output.demos)
    print(choice, summary)
