"""Rule scenarios: the task layouts to scale -> figure."""

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.plots.scenarios import plot_scenarios

with redirect_output(snakemake.log[0]):
    config = from_dict(snakemake.config, source="snakemake config")
    plot_scenarios(config, list(config.tasks), snakemake.output.figure)
    print("drew", list(config.tasks))
