"""Rule fig_episodes: Fig 9-13 from one evaluation episode per method (the documented rule:
episode 0 of the evaluation rollouts, first seed; the expert on the same episode).

Inputs: ``imitation`` and ``baseline`` (the evaluation traces of roles.imitation_optimal and
roles.baseline, first seed, one per task in evaluation.tasks order), ``expert`` (the expert's
traces, same order). Config: ``evaluation.tasks``, ``roles``; the environment sections (for the
obstacles drawn in Fig 10 and 12).
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.pipeline.reads import job_config
from auvpaper.plots.episodes import episode_trace, plot_time_series, plot_trajectories

with job_config(snakemake) as config:
    i, out, roles = snakemake.input, snakemake.output, config.roles
    period = config.sim.control_period_s
    files = {name: dict(zip(config.evaluation.tasks, i[key], strict=True))
             for name, key in ((roles.imitation_optimal, "imitation"),
                               (roles.baseline, "baseline"), ("expert", "expert"))}

    def traces(task, methods):
        return {m: episode_trace(files[m][task]) for m in methods}

    both = (roles.imitation_optimal, roles.baseline)
    for ext in ("", "_pdf"):
        plot_time_series(traces("original", both + ("expert",)), period, out["fig09" + ext],
                         "Original task")
        plot_trajectories(config, [("original", traces("original", both))], out["fig10" + ext])
        plot_time_series(traces("continuous", both), period, out["fig11" + ext],
                         "Continuous obstacles")
        plot_trajectories(config, [("continuous", traces("continuous", both)),
                                   ("dense_closure", traces("dense_closure", both))],
                          out["fig12" + ext])
        plot_time_series(traces("dense_closure", both), period, out["fig13" + ext],
                         "Dense closure obstacles")
