"""Rule formations_comparison: each trained formation against the zero-shot column of its
length (the one-follower policies copied down the column), per method: success and each
position's tracking error, trained - zero-shot with bootstrap CIs (``auvpaper.eval.columns``;
each side grouped by its own study's expert replicates: params.configs, each formation's)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import pandas as pd

from auvpaper.config import from_dict
from auvpaper.eval.columns import compare_trained
from auvpaper.io import write_csv
from auvpaper.pipeline.reads import job_config
from auvpaper.plots.markdown import formations_markdown

with job_config(snakemake) as config:
    frames = []
    for name, zero, trained, own in zip(snakemake.params.names, snakemake.input.zero_shot,
                                        snakemake.input.trained, snakemake.params.configs,
                                        strict=True):
        formation = from_dict(own, source=f"formation {name} (config key formations)")
        frames.append(compare_trained(config, pd.read_csv(zero), pd.read_csv(trained),
                                      formation).assign(formation=name))
    table = pd.concat(frames, ignore_index=True)
    write_csv(table, snakemake.output.csv)
    formations_markdown(table, dict(zip(snakemake.params.names, snakemake.params.reasons,
                                        strict=True)), snakemake.output.md)
    print(table.to_string())
