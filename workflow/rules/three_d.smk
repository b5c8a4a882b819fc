# The study on the 3-D tasks (config key three_d_study, docs/three_d.md, SPEC §14): the paper's
# whole chain again with depth as a decision (experts, demonstrations with depth, MAGAIL, IPPO,
# BC, evaluation, Table 3, the claims), a module of workflow/study.smk with its config merged
# from its file and every path under results/three_d/; then its verdicts beside the nominal
# ones and the trajectories in top and side views. `snakemake --cores 2 three_d`; the default
# target does not run it. It shares nothing with the nominal study (another environment).

from auvpaper.pipeline.derived import THREE_D_PREFIX

if config.get("three_d_study"):
    THREE_D = read_variants([config["three_d_study"]], config, key="three_d_study")[0]
    # what the 3-D study is run for: its claims, Table 3, learning curves and trajectories
    THREE_D_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv",
                       "results/table3.md", "results/summary/experts.csv",
                       "results/eval/summary.csv", "figures/fig08.png", "figures/three_d.png"]

    load_study("three_d_study", THREE_D.config, THREE_D_PREFIX)

    rule three_d_comparison:
        """The 3-D study's verdicts beside the nominal ones (claims matrix of the two studies)
        and both studies' Table 3."""
        input:
            claims=["results/claims.csv", f"{THREE_D_PREFIX}/results/claims.csv"],
            parts=["results/claims_parts.csv", f"{THREE_D_PREFIX}/results/claims_parts.csv"],
            table3=["results/table3.csv", f"{THREE_D_PREFIX}/results/table3.csv"],
            summary=["results/eval/summary.csv", f"{THREE_D_PREFIX}/results/eval/summary.csv"],
        output:
            csv="results/three_d/claims_matrix.csv",
            md="results/three_d/claims_matrix.md",
            table3="results/three_d/table3.md",
            figure="figures/three_d/claims_matrix.png",
            claims="results/three_d/claims.csv",  # the nominal claims with column robust
            differences="results/three_d/differences.csv",  # none: no task in common
        params:
            code=script_code("claims_matrix.py"),
            reads=job_reads("claims_matrix"),
            studies=["nominal", "three_d"],
            reasons=["the study as configured (planar)", THREE_D.reason],
        log:
            "logs/three_d_comparison.log",
        localrule: True
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../scripts/claims_matrix.py"

    rule three_d:
        """Target: the study on the 3-D tasks and its verdicts beside the nominal ones."""
        input:
            rules.three_d_comparison.output,
            [f"{THREE_D_PREFIX}/{f}" for f in THREE_D_OUTPUTS],
