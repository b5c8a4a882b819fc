"""Rule robustness_world: every final policy (input.finals, each in its run folder
``auvpaper.study.run_dir``, which names its method and seed) in one world of the robustness
sweeps (wildcard world: nominal, or a sweep's other values)."""

import torch

from auvpaper.config import from_dict
from auvpaper.eval.robustness import run_world
from auvpaper.io import redirect_output
from auvpaper.rl.train import load_model
from auvpaper.study import run_of

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    torch.set_num_threads(snakemake.threads)  # noqa: F821
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    policies = {run_of(f): load_model(config, f) for f in snakemake.input.finals}  # noqa: F821
    frame = run_world(config, snakemake.wildcards.world, policies,  # noqa: F821
                      snakemake.output.csv)  # noqa: F821
    print(frame.groupby(["value", "method"], dropna=False).success_rate.mean().unstack())
