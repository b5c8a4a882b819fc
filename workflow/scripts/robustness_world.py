"""Rule robustness_world: every final policy (input.finals, each in its run folder
``auvpaper.pipeline.study.run_dir``, which names its method and seed) in one world of the robustness
sweeps (wildcard world: nominal, or a sweep's other values)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.robustness import run_world
from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of
from auvpaper.rl.policy import load_actors

with job_config(snakemake) as config:
    policies = {run_of(f): load_actors(config, f) for f in snakemake.input.finals}
    frame = run_world(config, snakemake.wildcards.world, policies,
                      snakemake.output.csv)
    print(frame.groupby(["value", "method"], dropna=False).success_rate.mean().unstack())
