# Benchmarks as outputs (`snakemake --cores 2 bench`, not part of the default run): each is one
# `auvpaper bench ... --json` on this machine, its numbers in results/bench/, from which
# `snakemake docs` writes docs/speed.md's blocks. Each job takes every core it is given, so the
# benchmarks run one at a time on an otherwise idle machine; time them alone, not beside a run.

BENCH = "results/bench"


rule bench_environment:
    """The batched environment's agent-steps/s at the config's bench.num_envs, one thread."""
    output:
        f"{BENCH}/environment.json",
    log:
        "logs/bench/environment.log",
    threads: 256  # Snakemake caps it at --cores: the job has the machine to itself
    shell:
        "auvpaper bench env --json > {output}.tmp 2> {log} && mv {output}.tmp {output}"


rule bench_models:
    """Each vehicle model's agent-steps/s at 1,024 parallel episodes, one thread, and its speed
    over the planar model's (docs/three_d.md), the median of five interleaved passes."""
    output:
        f"{BENCH}/models.json",
    log:
        "logs/bench/models.log",
    threads: 256  # Snakemake caps it at --cores: the job has the machine to itself
    shell:
        "auvpaper bench env --models planar six_dof three_d --num-envs 1024 --repeats 5 --json "
        "> {output}.tmp 2> {log} && mv {output}.tmp {output}"


rule bench_stacking:
    """Training episodes/s of a group of 1, 2, 5 and 10 runs of one method in one process, the
    fastest of three timings (the stacking factors `auvpaper schedule` rescales seed groups
    with: one slow timing of one size on a shared VM moved the 16-core speed-up by 0.4x)."""
    output:
        f"{BENCH}/stacking_{{method}}.json",
    log:
        "logs/bench/stacking_{method}.log",
    wildcard_constraints:
        method="ippo|magail_optimal",
    threads: 256  # Snakemake caps it at --cores: the job has the machine to itself
    shell:
        "auvpaper bench train --seeds 1 2 5 10 --method {wildcards.method} --episodes 300 "
        "--repeat 3 --json > {output}.tmp 2> {log} && mv {output}.tmp {output}"


rule bench_kernels:
    """Each training kernel's product rate against this CPU's best at its shapes, and its share
    of a MAGAIL training group (`auvpaper bench kernels`)."""
    output:
        f"{BENCH}/kernels.json",
    log:
        "logs/bench/kernels.log",
    threads: 256  # Snakemake caps it at --cores: the job has the machine to itself
    shell:
        "auvpaper bench kernels --full --json > {output}.tmp 2> {log} && mv {output}.tmp {output}"


rule bench:
    """Target: every benchmark of results/bench/ (docs/speed.md)."""
    input:
        rules.bench_environment.output,
        rules.bench_models.output,
        expand(f"{BENCH}/stacking_{{method}}.json", method=["ippo", "magail_optimal"]),
        rules.bench_kernels.output,
    localrule: True
