# Where the paper's 43 % could come from (config mechanism, docs/mechanism.md; SPEC §13): every
# method's final policies (all seeds) in the dense closure under hypothesis levels, a job per
# level, then the gap table judged by the rule fixed before any level ran. Not in the default
# run: `snakemake --cores 2 mechanism`. The levels change the world or the evaluation only, so
# they play the nominal study's policies (no training of their own).

# MECHANISM_LEVELS and mechanism_level_params live in common.smk.

rule mechanism_level:
    input:
        finals=run_files("final.pt"),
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
        "benchmarks/mechanism_level/{level}.tsv"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/mechanism_level.py"


rule mechanism_table:
    input:
        rows=expand("results/mechanism/levels/{level}.csv", level=MECHANISM_LEVELS),
    output:
        table="results/mechanism/table.csv",
        table_md="results/mechanism/table.md",
        methods="results/mechanism/methods.csv",
        png=report("figures/mechanism.png", caption="../report/mechanism.rst",
                   category="Figures"),
    params:
        code=script_code("mechanism_table.py"),
        reads=job_reads("mechanism_table"),
    log:
        "logs/mechanism_table.log",
    localrule: True
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/mechanism_table.py"


rule mechanism:
    input:
        rules.mechanism_table.output,
