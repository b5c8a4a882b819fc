"""Rules mechanism_level, mechanism_retrained, mechanism_more_seeds: every final policy
(input.policies, each in its run folder, which names its method and seed) in the dense closure
under one hypothesis level (wildcard level, else the nominal one; ``auvpaper.eval.mechanism``);
at a budget level, each run's snapshot at that share of its training (input.policies: its
snapshots.pt)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.mechanism import level_budget, run_levels
from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import run_of
from auvpaper.rl.policy import load_actors, load_actors_at

with job_config(snakemake) as config:
    level = getattr(snakemake.wildcards, "level", "nominal")  # the more seeds: the nominal world
    share = level_budget(config, level)
    if share < 1:
        loaded = {run_of(f): load_actors_at(config, f, share) for f in snakemake.input.policies}
        policies = {run: policy for run, (policy, _) in loaded.items()}
        episodes = {run: episode for run, (_, episode) in loaded.items()}
    else:
        policies = {run_of(f): load_actors(config, f) for f in snakemake.input.policies}
        episodes = None
    frame = run_levels(config, policies, snakemake.output.csv, [level], episodes)
    print(frame.groupby("method").success_rate.mean())
