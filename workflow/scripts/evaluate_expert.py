"""Rule evaluate_expert: the optimal expert (each agent's selected snapshot) on every evaluation
task."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.evaluate import evaluate
from auvpaper.pipeline.reads import job_config
from auvpaper.rl.expert_selection import load_snapshots, pair_model, read_selection

with job_config(snakemake) as config:
    choice = read_selection(snakemake.input.selection)["optimal"]
    model = pair_model(config, load_snapshots(snakemake.input.snapshots, config),
                       *choice.episodes)
    traces = dict(zip(config.evaluation.tasks, snakemake.output.traces, strict=True))
    replicate = int(snakemake.wildcards.replicate)
    print(evaluate(config, model, "expert", replicate, traces, snakemake.output.metrics, {
        f"{agent}_checkpoint_episode": episode
        for agent, episode in zip(config.agents, choice.episodes, strict=True)}))
