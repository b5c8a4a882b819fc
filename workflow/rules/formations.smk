# Trained formations (config key formations, docs/formations.md): the paper's whole chain again with a
# column of n followers (experts, demonstrations of every agent, MAGAIL with a discriminator per
# agent, IPPO, BC), each a module of workflow/study.smk with its config merged from its file and
# every path under results/formations/{name}/, evaluated like the zero-shot columns and compared
# with them. `snakemake --cores 2 formations` runs them all, `formation_{name}` one; the default
# target does not.

from auvpaper.pipeline.derived import formation_length, formation_prefix

FORMATIONS = read_variants(config["formations"], config, key="formations")
# what a formation's study is run for: the learning curves, Table 3, the column evaluation
FORMATION_OUTPUTS = ["results/eval/summary.csv", "results/summary/training.csv",
                     "results/summary/experts.csv", "results/table3.csv", "figures/fig08.png",
                     "results/columns/table.csv", "results/columns/slopes.csv"]


for _formation in FORMATIONS:
    load_study(f"formation_{_formation.name}", _formation.config,
               formation_prefix(_formation.name))

    rule:
        name:
            f"formation_{_formation.name}"
        input:
            [f"{formation_prefix(_formation.name)}/{f}" for f in FORMATION_OUTPUTS],


rule formations_comparison:
    """The trained formations' verdicts and tables beside the nominal study's."""
    input:
        zero_shot=[f"results/columns/followers{formation_length(f, COLUMN_LENGTHS)}.csv"
                   for f in FORMATIONS],
        trained=[f"{formation_prefix(f.name)}/results/columns/"
                 f"followers{formation_length(f, COLUMN_LENGTHS)}.csv" for f in FORMATIONS],
    output:
        csv="results/formations/comparison.csv",
        md="results/formations/comparison.md",
    params:
        code=script_code("formations_comparison.py"),
        names=[f.name for f in FORMATIONS],
        reasons=[f.reason for f in FORMATIONS],
        reads=job_reads("formations_comparison"),
        configs=[f.config for f in FORMATIONS],  # whose experts each trained run learned from
    log:
        "logs/formations_comparison.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/formations_comparison.py"


rule formations:
    """Target: every trained formation study (config formations) and their comparison."""
    input:
        rules.formations_comparison.output,
        [f"{formation_prefix(f.name)}/{o}" for f in FORMATIONS for o in FORMATION_OUTPUTS],
