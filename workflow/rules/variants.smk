# Study variants (config key variants; auvpaper.variants): the whole study again under another
# simulator assumption, each a module of workflow/study.smk with its config merged from its file
# and every path under results/variants/{name}/; then the verdict matrix over all studies.
# `snakemake --cores 2 variants` runs them all, `variant_{name}` one; the default target runs
# the nominal study only. A variant that changes only keys its training does not read
# (auvpaper.variants.shares_training) runs none of the training rules: its jobs read the
# nominal study's training files in place (common.smk, `trained`), so the nominal training
# rules, their params and their files' mtimes decide when its evaluation reruns, and running the
# variant changes no nominal file.

from auvpaper.variants import module_config, read_variants, shares_training, variant_prefix

VARIANTS = read_variants(config["variants"], config)
SHARED_TRAINING = [v.name for v in VARIANTS if shares_training(v, config)]
# what a variant's study is run for: its claims, Table 3 and what they rest on
VARIANT_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv",
                   "results/calibration/vehicle.csv", "results/summary/experts.csv",
                   "figures/fig08.png"]

for _variant in VARIANTS:
    _shared = _variant.name in SHARED_TRAINING
    load_study(f"variant_{_variant.name}", module_config(_variant, _shared),
               variant_prefix(_variant.name), TRAINING_RULES if _shared else ())

    rule:
        name:
            f"variant_{_variant.name}"
        input:
            [f"{variant_prefix(_variant.name)}/{f}" for f in VARIANT_OUTPUTS],


rule claims_matrix:
    input:
        claims=["results/claims.csv",
                *[f"{variant_prefix(v.name)}/results/claims.csv" for v in VARIANTS]],
        parts=["results/claims_parts.csv",
               *[f"{variant_prefix(v.name)}/results/claims_parts.csv" for v in VARIANTS]],
        table3=["results/table3.csv",
                *[f"{variant_prefix(v.name)}/results/table3.csv" for v in VARIANTS]],
    output:
        csv="results/variants/claims_matrix.csv",
        md="results/variants/claims_matrix.md",
        table3="results/variants/table3.md",
        figure="figures/variants/claims_matrix.png",
        claims="results/variants/claims.csv",  # the nominal claims table with column robust
    params:
        code=script_code("claims_matrix.py"),
        studies=["nominal", *[v.name for v in VARIANTS]],
        reasons=["the study as configured",
                 *[v.reason + (" Shares the nominal training: its claims about learning are the "
                               "nominal ones by construction." if v.name in SHARED_TRAINING
                               else "") for v in VARIANTS]],
    log:
        "logs/claims_matrix.log",
    localrule: True
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/claims_matrix.py"


rule variants:
    input:
        rules.claims_matrix.output,
