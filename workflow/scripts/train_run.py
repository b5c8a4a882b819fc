"""Rules train_{method}_seeds*: one method with a group of seeds, trained together.

params.name: the method; output.curves[j]: run j's curve.csv in its run folder
(``auvpaper.study.run_dir``; its other outputs beside it; the seed is read from that folder, so
regrouping the seeds changes no param); input.demos: the demonstration files of the method's
seeds (none for IPPO), of which seed s uses its expert replicate's
(``auvpaper.study.expert_of``)."""

from pathlib import Path

from auvpaper.config import from_dict
from auvpaper.io import redirect_output
from auvpaper.rl.runs import run_group
from auvpaper.study import demos_path, expert_of, run_seed, study_input

with redirect_output(snakemake.log[0]):
    config = from_dict(snakemake.config, source="snakemake config")
    p = snakemake.params
    out_dirs = [Path(c).parent for c in snakemake.output.curves]
    seeds = [run_seed(d) for d in out_dirs]
    demos = None
    if snakemake.input.demos:
        # each seed's own replicate's file, among the method's (auvpaper.study.expert_of)
        kind = config.methods[p.name]
        demos = [study_input(snakemake.input.demos,
                             demos_path(expert_of(s, config.experts.seeds), kind.demos))
                 for s in seeds]
    curves = run_group(config, p.name, seeds, out_dirs, demos, threads=snakemake.threads)
    for s, curve in zip(seeds, curves, strict=True):
        tail = curve.tail(max(1, len(curve) // 10))[["return_leader", "return_follower"]]
        print(f"{p.name} seed {s}, last 10 %:", tail.mean().round(2).to_dict())
