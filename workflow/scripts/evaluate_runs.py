"""Rules evaluate_{method}_seeds*: the final policies of a group of seeds of one method, one after
the other in one process, on every evaluation task.

output.metrics[j] and output.traces: each run's metrics.csv and {task}.h5 in its evaluation
folder (``auvpaper.pipeline.study.eval_dir``; the seed is read from that folder, so regrouping the
seeds changes no param); input.finals: the final.pt of every seed of the method, of which each run
reads its own. A run's outputs are the same as when it is evaluated alone (rollout seeds come
from evaluation.seed, not from the process)."""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

from auvpaper.eval.evaluate import evaluate, group_runs
from auvpaper.pipeline.reads import job_config
from auvpaper.rl.policy import load_actors

with job_config(snakemake) as config:
    p, out = snakemake.params, snakemake.output
    tasks = config.evaluation.tasks
    for run in group_runs(snakemake.input.finals, out.metrics, out.traces, tasks):
        model = load_actors(config, run.final)
        print(f"{p.name} seed {run.seed}:")
        print(evaluate(config, model, p.name, run.seed, run.traces, run.metrics,
                       {"source": str(run.final)}))
