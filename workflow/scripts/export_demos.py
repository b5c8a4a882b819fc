"""Rule export_demos: roll out one selection and write its demonstrations to HDF5."""

import torch

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.experts import export, read_selection

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    torch.set_num_threads(snakemake.threads)  # noqa: F821
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    choice = read_selection(snakemake.input.selection)[snakemake.wildcards.selection]  # noqa: F821
    summary = export(config, snakemake.input.snapshots, choice, snakemake.output.demos)  # noqa: F821
    print(choice, summary)
