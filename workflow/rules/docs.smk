# The docs as pipeline outputs (`snakemake --cores 2 docs`, not part of the default target: it
# edits the checkout's pages). Every generated block of README.md and docs/ is an output of rule
# doc_block, `results/docs/{block}.md`, built by the function registered for it in
# auvpaper.docs.blocks from the outputs of the target it documents; every file docs/ shows of a
# run is copied by rule doc_copy to `results/docs/copies/{path}` and then to docs/run/{path},
# where {path} is the file's path in the run (auvpaper.docs.pages.shown: what the pages show);
# rule docs writes them into the pages. The blocks come from the registry, the copies from the
# pages, never from a list kept here: the default run's always (so `snakemake docs` runs it
# first); a block of a target beyond it once the target ran in this folder (its outputs all
# present), a copy once its file is here; the comparisons with another run when `docs.before` /
# `docs.bf16` name one.

include: "docs_inputs.smk"


rule doc_block:
    """A generated block of README.md or docs/ (auvpaper.docs.blocks), its first line the run it
    came from (commit, CPU, date)."""
    input:
        block_inputs,
    output:
        f"{DOCS}/{{block}}.md",
    params:
        code=script_code("doc_block.py"),
        reads=job_reads("doc_block"),
        other=lambda w: compared_run(w.block) or "",
        workflow=lambda w: workflow_digest() if BLOCKS[w.block].target == WORKFLOW else "",
    wildcard_constraints:
        block="|".join(BLOCKS),
    log:
        "logs/docs/{block}.log",
    localrule: True
    script:
        "../scripts/doc_block.py"


rule doc_copy:
    """A figure or table of the run that docs/ shows (docs/run/{path}), copied."""
    input:
        "{path}",
    output:
        f"{DOCS}/copies/{{path}}",
    wildcard_constraints:
        path="|".join(re.escape(p) for p in SHOWN),
    log:
        "logs/docs/copies/{path}.log",
    localrule: True
    shell:
        "(cp {input} {output}.tmp && mv {output}.tmp {output}) > {log} 2>&1"


rule docs:
    """Target: write every block and copy of results/docs/ into README.md and docs/ (the default
    run's, and those of every target that ran in this folder)."""
    input:
        blocks=lambda w: [f"{DOCS}/{b}.md" for b in BLOCKS if documented(b)],
        copies=lambda w: [f"{DOCS}/copies/{path}" for path in copied()],
    params:
        code=script_code("docs.py"),
        reads=job_reads("docs"),
    log:
        "logs/docs.log",
    localrule: True
    script:
        "../scripts/docs.py"
