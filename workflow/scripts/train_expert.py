"""Rules train_expert_*: IPPO on the evaluation rewards (of training.task, the paper's original
task) for a group of expert replicates, trained together; replicate k's outputs in
results/experts/e{k}/train/ (the seed is read from that folder, output.curves)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from pathlib import Path

from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.study import replicate_of_dir
from auvpaper.rl.train import RunSpec, train_group

with job_config(snakemake) as config:
    e = config.experts
    out_dirs = [Path(c).parent for c in snakemake.output.curves]
    seeds = [replicate_of_dir(d) for d in out_dirs]
    specs = [RunSpec(run="expert", seed=s, ppo=config.ppo[e.ppo], episodes=e.episodes,
                     checkpoint_every=e.checkpoint_every, task=config.training.task)
             for s in seeds]
    curves = train_group(config, specs, out_dirs, threads=snakemake.threads)
    for s, curve in zip(seeds, curves, strict=True):
        print(f"expert seed {s}, last 100 episodes:")
        print(curve.tail(100)[[f"return_{a}" for a in config.agents] + ["success"]].mean())
