# The docs as outputs of a finished run (`snakemake --cores 2 docs`): README.md's and docs/'s
# generated blocks and the figures docs/ shows, rewritten from this folder's results by
# docs/refresh.py, with the wall time read from the run's own Snakemake log. Not part of the
# default target: it edits the checkout's pages. It declares no inputs, so it never reruns the
# study (a newer checkout's code digests would): it reads what the last complete run wrote.

rule docs:
    """Target: rewrite README.md's and docs/'s generated blocks and figures from this folder's
    finished run (docs/refresh.py; the run's wall time from its Snakemake log)."""
    params:
        code=script_code("docs.py"),
        reads=job_reads("docs"),
    log:
        "logs/docs.log",
    localrule: True
    script:
        "../scripts/docs.py"
