# Study variants (config key variants; auvpaper.pipeline.derived): the whole study again under another
# simulator assumption, each a module of workflow/study.smk with its config merged from its file
# and every path under results/variants/{name}/; then the verdict matrix over all studies.
# `snakemake --cores 2 variants` runs them all, `variant_{name}` one; the default target runs
# the nominal study only. A variant runs only the training jobs whose declared reads differ
# from the nominal study's (auvpaper.pipeline.derived.shared_training: the experts' chain, each
# method's runs): for the others its jobs read the nominal study's files in place (common.smk,
# `trained_expert`, `trained_run`), so the nominal training rules, their params and their
# files' mtimes decide when its evaluation reruns, and running the variant changes no nominal
# file.

from auvpaper.pipeline.derived import module_config, read_variants, shared_training, variant_prefix

VARIANTS = read_variants(config["variants"], config)
SHARED_TRAINING = {v.name: shared_training(v.config, config) for v in VARIANTS}
# what a variant's study is run for: its claims, Table 3 and what they rest on
VARIANT_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv",
                   "results/calibration/vehicle.csv", "results/summary/experts.csv",
                   "figures/fig08.png"]

for _variant in VARIANTS:
    load_study(f"variant_{_variant.name}",
               module_config(_variant, SHARED_TRAINING[_variant.name]),
               variant_prefix(_variant.name))

    rule:
        name:
            f"variant_{_variant.name}"
        input:
            [f"{variant_prefix(_variant.name)}/{f}" for f in VARIANT_OUTPUTS],


if any(v.name == "six_dof" for v in VARIANTS):

    rule six_dof:  # the 6-DOF vehicle: the two models side by side, and the study under it
        """Target: the 6-DOF vehicle's models and the study under it."""
        input:
            rules.vehicle_models.output,
            rules.variant_six_dof.input,


rule claims_matrix:
    """The verdict matrix: each claim's verdict in the nominal study and every variant."""
    input:
        claims=["results/claims.csv",
                *[f"{variant_prefix(v.name)}/results/claims.csv" for v in VARIANTS]],
        parts=["results/claims_parts.csv",
               *[f"{variant_prefix(v.name)}/results/claims_parts.csv" for v in VARIANTS]],
        table3=["results/table3.csv",
                *[f"{variant_prefix(v.name)}/results/table3.csv" for v in VARIANTS]],
        summary=["results/eval/summary.csv",
                 *[f"{variant_prefix(v.name)}/results/eval/summary.csv" for v in VARIANTS]],
    output:
        csv="results/variants/claims_matrix.csv",
        md="results/variants/claims_matrix.md",
        table3="results/variants/table3.md",
        figure="figures/variants/claims_matrix.png",
        claims="results/variants/claims.csv",  # the nominal claims table with column robust
        differences="results/variants/differences.csv",  # success, variant - nominal, paired
    params:
        code=script_code("claims_matrix.py"),
        reads=job_reads("claims_matrix"),
        studies=["nominal", *[v.name for v in VARIANTS]],
        reasons=["the study as configured",
                 *[v.reason + SHARED_TRAINING[v.name].reason() for v in VARIANTS]],
    log:
        "logs/claims_matrix.log",
    localrule: True
    threads: 1
    resources:
        **SMALL_JOB,
    script:
        "../scripts/claims_matrix.py"


rule variants:  # the matrix, and each variant's study as `variant_{name}` makes it
    """Target: every study variant and the verdict matrix."""
    input:
        rules.claims_matrix.output,
        [getattr(rules, f"variant_{v.name}").input for v in VARIANTS],
