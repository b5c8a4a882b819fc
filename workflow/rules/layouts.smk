# Unseen layouts (config layouts, SPEC §12, docs/robustness.md; auvpaper.sim.layouts,
# auvpaper.eval.layouts): every method's final policies (all seeds) on generated layouts never
# used in training or tuning. A job per family (every level and layout, every policy in one batch
# per layout), then the tables and the answer, then the figures. Part of the default run (rule
# study in workflow/study.smk); `snakemake --cores 2 layouts` runs it alone.

# LAYOUT_FAMILIES and layout_family_params live in common.smk (checked with the config there).

rule layout_family:
    """Every final policy on one family of generated layouts never used in training, per level."""
    input:
        finals=run_files("final.pt"),
    output:
        csv="results/layouts/rows/{family}.csv",
        examples="results/layouts/examples/{family}.h5",
    params:
        code=script_code("layout_family.py"),
        reads=lambda w: job_reads("layout_family", family=w.family),
    wildcard_constraints:
        family="|".join(LAYOUT_FAMILIES),
    log:
        "logs/layouts/{family}.log",
    benchmark:
        "benchmarks/layout_family/{family}.tsv"
    threads: 1
    resources:
        # measured (default config, docs/robustness.md "Unseen layouts"): ~1-2 min per family
        mem_mb=1500,
        runtime=20,
    script:
        "../scripts/layout_family.py"


rule layout_tables:
    """The unseen layouts' tables with CIs, the route keeping per family and the answer to 'does
    it generalise'."""
    input:
        rows=expand("results/layouts/rows/{family}.csv", family=LAYOUT_FAMILIES),
    output:
        tables=expand("results/layouts/{family}.csv", family=LAYOUT_FAMILIES),
        degradation="results/layouts/degradation.csv",
        answer="results/layouts/answer.csv",
        answer_md="results/layouts/answer.md",
        routes="results/layouts/routes.csv",
    params:
        code=script_code("layout_tables.py"),
        reads=job_reads("layout_tables"),
    log:
        "logs/layout_tables.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/layout_tables.py"


rule fig_layouts:
    """The unseen layouts drawn: success per level and example layouts with trajectories."""
    input:
        tables=expand("results/layouts/{family}.csv", family=LAYOUT_FAMILIES),
        examples=expand("results/layouts/examples/{family}.h5", family=LAYOUT_FAMILIES),
    output:
        png=report("figures/layouts.png", caption="../report/layouts.rst", category="Figures"),
        examples=report("figures/layouts_examples.png", caption="../report/layouts.rst",
                        category="Figures"),
    params:
        code=script_code("fig_layouts.py"),
        reads=job_reads("fig_layouts"),
    log:
        "logs/fig_layouts.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/fig_layouts.py"


LAYOUT_OUTPUTS = [
    *expand("results/layouts/{family}.csv", family=LAYOUT_FAMILIES),
    "results/layouts/degradation.csv",
    "results/layouts/answer.csv",
    "results/layouts/answer.md",
    "figures/layouts.png",
    "figures/layouts_examples.png",
]


rule layouts:
    """Target: the unseen layouts alone."""
    input:
        LAYOUT_OUTPUTS,
