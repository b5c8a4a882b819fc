# Where the paper's 43 % could come from (config mechanism, docs/mechanism.md; SPEC §13): every
# method's final policies (all seeds) in the dense closure under hypothesis levels, a job per
# level, then the gap table judged by the rule fixed before any level ran. Not in the default
# run: `snakemake --cores 2 mechanism`. The evaluation-only levels (mechanism.levels) change
# the world or the evaluation, so they play the nominal study's policies. A retrained level
# (mechanism.retrained) is a study of its own, a module of workflow/study.smk under
# results/mechanism/studies/{name}/ like a variant: it trains what its overlay changes and
# reads every other nominal training job's files in place (auvpaper.pipeline.derived.shared_training),
# and its runs play the nominal world beside the nominal ones; its claims join the nominal's
# in a verdict matrix.

from auvpaper.pipeline.derived import mechanism_prefix, module_config, retrained_variants, shared_training

# MECHANISM_LEVELS, study_run_files and load_more_seeds live in common.smk; the rules that play
# the nominal study's own policies (the evaluation-only levels, the more seeds, the paper-sized
# draw) in mechanism_levels.smk, which every draw has too.
RETRAINED = retrained_variants(config)
RETRAINED_SHARED = {v.name: shared_training(v.config, config) for v in RETRAINED}
RETRAINED_LEVELS = [v.name for v in RETRAINED]
# what a retrained level's study is run for: its claims and Table 3
RETRAINED_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv"]

for _v in RETRAINED:
    load_study(f"mechanism_{_v.name}", module_config(_v, RETRAINED_SHARED[_v.name]),
               mechanism_prefix(_v.name))


# Hypothesis 1's more seeds of the nominal study (mechanism_levels.smk plays and draws them).
load_more_seeds("mechanism_more_seeds", config)


rule mechanism_retrained:
    """One retrained hypothesis level's study evaluated on the nominal world."""
    input:
        policies=lambda w: study_run_files(mechanism_prefix(w.level), RETRAINED_SHARED[w.level],
                                           "final.pt"),
    output:
        csv="results/mechanism/levels/{level}.csv",
    params:
        code=script_code("mechanism_level.py"),
        reads=lambda w: job_reads("mechanism_level", level=w.level),
    wildcard_constraints:
        level="|".join(RETRAINED_LEVELS) or "no-retrained-level",
    log:
        "logs/mechanism/{level}.log",
    benchmark:
        "results/mechanism/benchmarks/mechanism_level/{level}.tsv"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/mechanism_level.py"


rule mechanism_table:
    """The mechanism study's table of levels and its verdict matrix."""
    input:
        rows=expand("results/mechanism/levels/{level}.csv",
                    level=[*MECHANISM_LEVELS, *RETRAINED_LEVELS]),
        claims=["results/claims.csv",
                *[f"{mechanism_prefix(n)}/results/claims.csv" for n in RETRAINED_LEVELS]],
        parts=["results/claims_parts.csv",
               *[f"{mechanism_prefix(n)}/results/claims_parts.csv" for n in RETRAINED_LEVELS]],
    output:
        table="results/mechanism/table.csv",
        table_md="results/mechanism/table.md",
        methods="results/mechanism/methods.csv",
        claims="results/mechanism/claims_matrix.csv",
        claims_md="results/mechanism/claims_matrix.md",
        png=report("figures/mechanism.png", caption="../report/mechanism.rst",
                   category="Figures"),
    params:
        code=script_code("mechanism_table.py"),
        reads=job_reads("mechanism_table"),
        studies=["nominal", *RETRAINED_LEVELS],
        reasons=["the study as configured",
                 *[v.reason + RETRAINED_SHARED[v.name].reason() for v in RETRAINED]],
    log:
        "logs/mechanism_table.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/mechanism_table.py"


rule mechanism:
    """Target: the mechanism study (docs/mechanism.md)."""
    input:
        rules.mechanism_table.output,
        MORE_SEEDS_OUTPUTS,
