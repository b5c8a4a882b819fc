"""Rule fig_episodes: Fig 9-13 from one evaluation episode per method (the documented rule:
episode 0 of the evaluation rollouts, first seed; the expert on the same episode)."""

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.plots.episodes import episode_trace, plot_time_series, plot_trajectories

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    seed = snakemake.params.seed  # noqa: F821
    period = config.sim.control_period_s
    out = snakemake.output  # noqa: F821

    def traces(task, methods):
        return {m: episode_trace(f"results/eval/expert/{task}.h5" if m == "expert"
                                 else f"results/eval/{m}/seed{seed}/{task}.h5")
                for m in methods}

    both = ("magail_optimal", "ippo")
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
