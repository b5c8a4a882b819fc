# Figures and tables of the paper, drawn from the pipeline's files only.

# The expert replicates' selection tables (results/experts/e{k}/selection.csv, experts.seeds).
_SELECTIONS = expert_files("selection.csv")


rule fig08:
    """Fig 8: learning curves of MAGAIL and IPPO (and the extra methods in fig08_extra)."""
    input:
        curves=run_files("curve.csv"),
        selections=_SELECTIONS,
    output:
        png=report("figures/fig08.png", caption="../report/fig08.rst", category="Figures"),
        pdf="figures/fig08.pdf",
        extra_png=report("figures/fig08_extra.png", caption="../report/fig08_extra.rst",
                         category="Figures"),
        extra_pdf="figures/fig08_extra.pdf",
    params:
        code=script_code("fig08.py"),
        reads=job_reads("fig08"),
    log:
        "logs/fig08.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/fig08.py"


rule scores:
    """The normalised scores per method with their CIs, and P(improvement) of the imitation
    methods."""
    input:
        training="results/summary/training.csv",
    output:
        png=report("figures/scores.png", caption="../report/scores.rst", category="Figures"),
        pdf="figures/scores.pdf",
    params:
        code=script_code("scores.py"),
        reads=job_reads("scores"),
    log:
        "logs/scores.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/scores.py"


rule table3:
    """Table 3: success rates of the final policies on the three tasks with their CIs, beside
    the paper's."""
    input:
        evaluation="results/eval/summary.csv",
    output:
        csv=report("results/table3.csv", caption="../report/table3.rst", category="Tables"),
        md="results/table3.md",
    params:
        code=script_code("table3.py"),
        reads=job_reads("table3"),
    log:
        "logs/table3.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/table3.py"


rule fig14:
    """Fig 14: the follower's tracking error under communication delay."""
    input:
        episodes="results/delay/episodes.csv",
        steps="results/delay/steps.csv",
        example="results/delay/example.csv",
    output:
        png=report("figures/fig14.png", caption="../report/fig14.rst", category="Figures"),
        pdf="figures/fig14.pdf",
    params:
        code=script_code("fig14.py"),
        reads=job_reads("fig14"),
    log:
        "logs/fig14.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/fig14.py"


rule claims:
    """The claims table: each claim's parts, intervals and verdict (claims.csv, claims.md,
    claims_parts.csv)."""
    input:
        training="results/summary/training.csv",
        evaluation="results/eval/summary.csv",
        delays="results/delay/episodes.csv",
        selections=_SELECTIONS,
        experts="results/summary/experts.csv",
    output:
        csv=report("results/claims.csv", caption="../report/claims.rst", category="Tables"),
        md="results/claims.md",
        parts="results/claims_parts.csv",
    params:
        code=script_code("claims.py"),
        reads=job_reads("claims"),
    log:
        "logs/claims.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/claims.py"


rule reference:
    """The run's per-run values of Table 3 and the claims, with its CPU, commit and date
    (results/reference.json): what `auvpaper compare` checks another run against."""
    input:
        table3="results/table3.csv",
        evaluation="results/eval/summary.csv",
        claims="results/claims.csv",
        parts="results/claims_parts.csv",
    output:
        json="results/reference.json",
    params:
        code=script_code("reference.py"),
        reads=job_reads("reference"),
    log:
        "logs/reference.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/reference.py"


_IMITATION, _BASELINE = STUDY_CONFIG.roles.imitation_optimal, STUDY_CONFIG.roles.baseline
_FIRST_EXPERT = expert_of(SEEDS[0], EXPERT_SEEDS)
# the traces of the example episodes (Fig 9-13 and the 3-D study's figure), one per task: the
# imitator's and the baseline's first seed, and the expert replicate that seed's imitation run
# learnt from, on the same episode
EPISODE_TRACES = {
    "imitation": [evaluated(_IMITATION, f"{eval_dir(_IMITATION, SEEDS[0])}/{task}.h5")
                  for task in EVAL_TASKS],
    "baseline": [evaluated(_BASELINE, f"{eval_dir(_BASELINE, SEEDS[0])}/{task}.h5")
                 for task in EVAL_TASKS],
    "expert": [evaluated("expert", f"{eval_dir('expert', _FIRST_EXPERT)}/{task}.h5")
               for task in EVAL_TASKS],
}


rule fig_episodes:
    """Figs 9-13: trajectories, distances, headings and tracking errors of example evaluation
    episodes."""
    input:
        **EPISODE_TRACES,
    output:
        fig09=report("figures/fig09.png", caption="../report/fig09.rst", category="Figures"),
        fig09_pdf="figures/fig09.pdf",
        fig10=report("figures/fig10.png", caption="../report/fig10.rst", category="Figures"),
        fig10_pdf="figures/fig10.pdf",
        fig11=report("figures/fig11.png", caption="../report/fig11.rst", category="Figures"),
        fig11_pdf="figures/fig11.pdf",
        fig12=report("figures/fig12.png", caption="../report/fig12.rst", category="Figures"),
        fig12_pdf="figures/fig12.pdf",
        fig13=report("figures/fig13.png", caption="../report/fig13.rst", category="Figures"),
        fig13_pdf="figures/fig13.pdf",
    params:
        code=script_code("fig_episodes.py"),
        reads=job_reads("fig_episodes"),
    log:
        "logs/fig_episodes.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/fig_episodes.py"


if STUDY_CONFIG.three_d.enabled:

    rule fig_three_d:
        """The 3-D study's trajectories: top and side views of one evaluation episode per
        method on each task (the episode of Fig 9-13)."""
        input:
            **EPISODE_TRACES,
        output:
            png=report("figures/three_d.png", caption="../report/three_d.rst",
                       category="Figures"),
            pdf="figures/three_d.pdf",
        params:
            code=script_code("fig_three_d.py"),
            reads=job_reads("fig_three_d"),
        log:
            "logs/fig_three_d.log",
        localrule: True
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../scripts/fig_three_d.py"


rule benchmarks_table:
    """Every job's time and memory from its benchmark file, and per rule
    (results/benchmarks*.csv)."""
    input:
        # every other output of the default target (rule study), so that every job with a
        # benchmark file has finished; a function, since later rule files add to the list
        lambda wildcards: [f for f in [*FINAL_OUTPUTS, *LAYOUT_OUTPUTS]
                           if f != "results/benchmarks.csv"],
    output:
        jobs="results/benchmarks.csv",
        rules="results/benchmarks_per_rule.csv",
    params:
        code=script_code("benchmarks_table.py"),
        reads=job_reads("benchmarks_table"),
    log:
        "logs/benchmarks_table.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/benchmarks_table.py"
