# Zero-shot columns (config columns, docs/formations.md, SPEC §12): every method's final one-follower
# policies (all seeds) in columns of n followers, the follower network copied to every position,
# on the evaluation tasks. A job per column length (each runs every policy on the same episodes
# in one batch per task), then the tables and the figures.

COLUMN_LENGTHS = list(STUDY_CONFIG.columns.followers)
LONGEST_COLUMN = max(COLUMN_LENGTHS)


rule column_length:
    """The final one-follower policies in a column of n followers, zero-shot: per run and task,
    and example traces."""
    input:
        finals=run_files("final.pt"),
    output:
        csv="results/columns/followers{n}.csv",
        examples="results/columns/followers{n}_examples.h5",
    params:
        code=script_code("column_length.py"),
        reads=job_reads("column_length"),
    wildcard_constraints:
        n="|".join(map(str, COLUMN_LENGTHS)),
    log:
        "logs/columns/followers{n}.log",
    benchmark:
        "benchmarks/column_length/followers{n}.tsv"
    threads: 1
    resources:
        # measured (default config, docs/formations.md): ~20-60 s per length
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/column_length.py"


rule column_tables:
    """The zero-shot columns' table with CIs and the slopes over the column's length."""
    input:
        lengths=expand("results/columns/followers{n}.csv", n=COLUMN_LENGTHS),
    output:
        table="results/columns/table.csv",
        slopes="results/columns/slopes.csv",
    params:
        code=script_code("column_tables.py"),
        reads=job_reads("column_tables"),
    log:
        "logs/column_tables.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/column_tables.py"


rule fig_columns:
    """The zero-shot columns drawn: rates over the column's length and example trajectories."""
    input:
        table="results/columns/table.csv",
        examples=f"results/columns/followers{LONGEST_COLUMN}_examples.h5",
    output:
        png=report("figures/columns.png", caption="../report/columns.rst", category="Figures"),
        trajectories=report("figures/columns_trajectories.png",
                            caption="../report/columns.rst", category="Figures"),
    params:
        code=script_code("fig_columns.py"),
        reads=job_reads("fig_columns"),
    log:
        "logs/fig_columns.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/fig_columns.py"
