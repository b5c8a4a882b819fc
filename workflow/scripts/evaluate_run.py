"""Rule evaluate_run: one run's final policy on every evaluation task."""

import torch

from auvpaper.config import from_dict
from auvpaper.eval.evaluate import evaluate
from auvpaper.io import redirect_output
from auvpaper.rl.train import load_model

with redirect_output(snakemake.log[0]):  # noqa: F821 (injected by Snakemake)
    torch.set_num_threads(snakemake.threads)  # noqa: F821
    config = from_dict(snakemake.config, source="snakemake config")  # noqa: F821
    wc = snakemake.wildcards  # noqa: F821
    model = load_model(config, snakemake.input.final)  # noqa: F821
    traces = dict(zip(snakemake.params.tasks, snakemake.output.traces, strict=True))  # noqa: F821
    print(evaluate(config, model, wc.method, int(wc.seed), traces,
                   snakemake.output.metrics, {"source": snakemake.input.final}))  # noqa: F821
