"""Rule fig_three_d: the 3-D study's trajectories, top and side views per task (SPEC §14).

Inputs: ``imitation``, ``baseline``, ``expert``: evaluation traces of roles.imitation_optimal,
roles.baseline (first seed) and the expert (the replicate that seed learned from), one per task
in evaluation.tasks order. Config: ``evaluation.tasks``, ``roles``, the environment sections.
Outputs: ``png``, ``pdf``.
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.episodes import episode_trace
from auvpaper.plots.three_d import plot_three_d_trajectories

with job_config(snakemake) as config:
    i, roles = snakemake.input, config.roles
    methods = {roles.imitation_optimal: i.imitation, roles.baseline: i.baseline,
               "expert": i.expert}
    panels = [(task, {m: episode_trace(files[k]) for m, files in methods.items()})
              for k, task in enumerate(config.evaluation.tasks)]
    for path in (snakemake.output.png, snakemake.output.pdf):
        plot_three_d_trajectories(config, panels, path)
