"""Rule train_expert: IPPO on the evaluation rewards (original task), with snapshots."""

from pathlib import Path

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.train import RunSpec, train

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    e = config.experts
    spec = RunSpec(run="expert", seed=e.seeds[0], ppo=config.ppo[e.ppo],
                   episodes=e.episodes, checkpoint_every=e.checkpoint_every)
    curve = train(config, spec, Path(snakemake.output.curve).parent,  # noqa: F821
                  threads=snakemake.threads)  # noqa: F821
    print(curve.tail(100)[["return_leader", "return_follower", "success"]].mean())
