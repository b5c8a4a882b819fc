# Draws of the study (config key draws; auvpaper.pipeline.derived.draw_config): the claims chain again,
# experts to claims, with every seed moved, each a module of workflow/study.smk with its paths
# under results/draws/{k}/, then the draws side by side (results/draws/table.md).
# `snakemake --cores 2 draws` runs them all, `draw_{k}` one; the default target does not. A draw
# shares nothing with the nominal study: it reads none of its files. Each draw hosts the
# mechanism's paper-sized draw too (mechanism_levels.smk: its own more seeds, greedy level and
# paper-sized studies): `snakemake --cores 2 draws_paper_sized` sets it beside the nominal one.

from auvpaper.pipeline.derived import draw_config, draw_prefix

DRAWS = list(range(1, STUDY_CONFIG.draws.count + 1))
# what a draw is run for: Table 3 and the claims, and what they rest on
DRAW_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv",
                "results/summary/experts.csv", "figures/fig08.png"]

for _k in DRAWS:
    _draw = draw_config(config, _k)
    load_study(f"draw_{_k}", _draw, draw_prefix(_k))
    load_more_seeds(f"draw_{_k}_mechanism_more_seeds", _draw, draw_prefix(_k))

    rule:
        name:
            f"draw_{_k}"
        input:
            [f"{draw_prefix(_k)}/{f}" for f in DRAW_OUTPUTS],


rule draws_table:
    """Each draw's verdicts and Table 3 beside the nominal draw's (results/draws/)."""
    input:
        table3=["results/table3.csv", *[f"{draw_prefix(k)}/results/table3.csv" for k in DRAWS]],
        claims=["results/claims.csv", *[f"{draw_prefix(k)}/results/claims.csv" for k in DRAWS]],
        parts=["results/claims_parts.csv",
               *[f"{draw_prefix(k)}/results/claims_parts.csv" for k in DRAWS]],
    output:
        csv="results/draws/table.csv",
        md="results/draws/table.md",
    params:
        code=script_code("draws_table.py"),
        reads=job_reads("draws_table"),
        draws=["nominal", *[f"draw{k}" for k in DRAWS]],
    log:
        "logs/draws_table.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/draws_table.py"


rule draws:
    """Target: every second draw of the study (config draws) and their comparison."""
    input:
        rules.draws_table.output,


rule draws_paper_sized_table:
    """The mechanism's paper-sized draw (hypothesis 1: how often a study of the paper's size
    prints the paper's dense-closure cells) in the nominal study and in each draw, side by side."""
    input:
        tables=["results/mechanism/more_seeds/paper_sized.csv",
                *[f"{draw_prefix(k)}/results/mechanism/more_seeds/paper_sized.csv"
                  for k in DRAWS]],
    output:
        csv="results/draws/paper_sized.csv",
        md="results/draws/paper_sized.md",
    params:
        code=script_code("draws_paper_sized.py"),
        reads=job_reads("draws_paper_sized"),
        draws=["nominal", *[f"draw{k}" for k in DRAWS]],
    log:
        "logs/draws_paper_sized.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/draws_paper_sized.py"


rule draws_paper_sized:
    """Target: the mechanism's paper-sized draw in the nominal study and every draw, side by
    side (trains each draw's study and its more seeds where they are missing)."""
    input:
        rules.draws_paper_sized_table.output,
