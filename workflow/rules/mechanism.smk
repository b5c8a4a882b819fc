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

from auvpaper.pipeline.derived import (MORE_SEEDS_PREFIX, mechanism_prefix, module_config, more_seeds,
                               more_seeds_variant, retrained_variants, shared_training)

# MECHANISM_LEVELS and study_run_files live in common.smk.
RETRAINED = retrained_variants(config)
RETRAINED_SHARED = {v.name: shared_training(v.config, config) for v in RETRAINED}
RETRAINED_LEVELS = [v.name for v in RETRAINED]
# what a retrained level's study is run for: its claims and Table 3
RETRAINED_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv"]

for _v in RETRAINED:
    load_study(f"mechanism_{_v.name}", module_config(_v, RETRAINED_SHARED[_v.name]),
               mechanism_prefix(_v.name))


# Hypothesis 1: more seeds of IPPO and MAGAIL-optimal (mechanism.more_seeds), trained by a study
# of the more seeds under results/mechanism/more_seeds/ (the nominal experts and demonstrations
# shared, in groups of ten seeds; of its rules only the two methods' training runs), played in
# the nominal dense closure (and under greedy actions, where the mechanism has that level), and
# the paper-sized studies drawn from every seed.
MORE_SEEDS = more_seeds(config)
_MORE = more_seeds_variant(config)
if _MORE is not None:
    load_study("mechanism_more_seeds",
               module_config(_MORE, shared_training(_MORE.config, config)), MORE_SEEDS_PREFIX)
MORE_SEEDS_LEVELS = ["nominal", *(["greedy"] if "greedy" in MECHANISM_LEVELS else [])]
MORE_SEEDS_OUTPUTS = ["results/mechanism/more_seeds/paper_sized.md",
                      "figures/mechanism_seeds.png"] if MORE_SEEDS else []


rule mechanism_more_seeds:
    """Hypothesis 1 of the dense-closure gap: the study's methods over more seeds, in the
    nominal dense closure and, where the mechanism has a greedy level, under greedy actions."""
    input:
        policies=[f"{MORE_SEEDS_PREFIX}/{run_dir(m, s)}/final.pt"
                  for m, seeds in MORE_SEEDS.items() for s in seeds],
    output:
        csv=f"{MORE_SEEDS_PREFIX}/levels/{{level}}.csv",
    params:
        code=script_code("mechanism_level.py"),
        reads=lambda w: job_reads("mechanism_level", level=w.level),
    wildcard_constraints:
        level="|".join(MORE_SEEDS_LEVELS),
    log:
        "logs/mechanism/more_seeds_{level}.log",
    benchmark:
        "results/mechanism/benchmarks/mechanism_level/more_seeds_{level}.tsv"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=15,
    script:
        "../scripts/mechanism_level.py"


rule mechanism_paper_sized:
    """Paper-sized studies (one expert, one and three seeds) drawn from the study's seeds and the
    more seeds: how often the paper's gap appears, with sampled and with greedy actions."""
    input:
        rows=["results/mechanism/levels/nominal.csv", f"{MORE_SEEDS_PREFIX}/levels/nominal.csv"],
        greedy=(["results/mechanism/levels/greedy.csv", f"{MORE_SEEDS_PREFIX}/levels/greedy.csv"]
                if "greedy" in MORE_SEEDS_LEVELS else []),
        evaluation="results/eval/summary.csv",
    output:
        seeds="results/mechanism/more_seeds/seeds.csv",
        table="results/mechanism/more_seeds/paper_sized.csv",
        md="results/mechanism/more_seeds/paper_sized.md",
        png=report("figures/mechanism_seeds.png", caption="../report/mechanism_seeds.rst",
                   category="Figures"),
    params:
        code=script_code("mechanism_paper_sized.py"),
        reads=job_reads("mechanism_paper_sized"),
    log:
        "logs/mechanism_paper_sized.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/mechanism_paper_sized.py"


rule mechanism_level:
    """One evaluation-only hypothesis level of the dense-closure gap: every final policy under
    it."""
    input:
        policies=lambda w: mechanism_policies(w.level),
    output:
        csv="results/mechanism/levels/{level}.csv",
    params:
        code=script_code("mechanism_level.py"),
        reads=lambda w: job_reads("mechanism_level", level=w.level),
    wildcard_constraints:
        level="|".join(MECHANISM_LEVELS),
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
