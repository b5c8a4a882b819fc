# The parts of the mechanism study (mechanism.smk, docs/mechanism.md) that play one study's own
# policies, in every study that derives from no other (common.smk, STANDALONE): the nominal one
# and each draw (draws.smk, `snakemake draws_paper_sized`). Each evaluation-only level plays
# every final policy; hypothesis 1's more seeds of IPPO and MAGAIL-optimal (mechanism.more_seeds),
# trained by a study module of them under results/mechanism/more_seeds/ (load_more_seeds: this
# study's experts and demonstrations shared, in groups of ten seeds), play the dense closure
# (and under greedy actions, where the mechanism has that level); the paper-sized studies are
# drawn from every seed.

from auvpaper.pipeline.derived import MORE_SEEDS_PREFIX, more_seeds

MORE_SEEDS = more_seeds(config)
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
