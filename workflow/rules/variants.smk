# Study variants (config key variants; auvpaper.variants): the whole study again under another
# simulator assumption, each a module of workflow/study.smk with its config merged from its file
# and every path under results/variants/{name}/; then the verdict matrix over all studies.
# `snakemake --cores 2 variants` runs them all, `variant_{name}` one; the default target runs
# the nominal study only. A variant that changes only keys its training does not read
# (auvpaper.variants.shares_training) runs none of the training rules: rule
# variant_{name}_training links the nominal study's training files into its folder instead,
# so the params and the mtimes of the nominal training decide when its evaluation reruns.

from auvpaper.variants import read_variants, shares_training, variant_prefix

VARIANTS = read_variants(config["variants"], config)
SHARED_TRAINING = [v.name for v in VARIANTS if shares_training(v, config)]
# what a variant's study is run for: its claims, Table 3 and what they rest on
VARIANT_OUTPUTS = ["results/claims.csv", "results/claims_parts.csv", "results/table3.csv",
                   "results/calibration/vehicle.csv", "results/summary/experts.csv",
                   "figures/fig08.png"]

for _variant in VARIANTS:
    # a module per variant, named at run time (Snakemake resolves `from _module` and the alias
    # from these variables: its dynamic module names)
    _module = f"variant_{_variant.name}"
    workflow.module(_module, snakefile="../study.smk", config=_variant.config,
                    prefix=variant_prefix(_variant.name))
    _alias = f"variant_{_variant.name}_"
    _shared = _variant.name in SHARED_TRAINING
    # `use rule * from _module [exclude the training rules] as _alias*`, written as the call the
    # parser makes of it, since the rules to exclude are known only here
    workflow.userule(rules=["*"], from_module=_module,
                     exclude_rules=TRAINING_RULES if _shared else [],
                     name_modifier=f"{_alias}*")(None)

    if _shared:

        rule:
            name:
                f"variant_{_variant.name}_training"
            input:
                TRAINING_OUTPUTS,
            output:
                [f"{variant_prefix(_variant.name)}/{f}" for f in TRAINING_OUTPUTS],
            params:
                code=script_code("share_training.py"),
                variant=_variant.name,
            log:
                f"logs/variants/{_variant.name}_training.log",
            localrule: True
            threads: 1
            resources:
                mem_mb=200,
                runtime=5,
            script:
                "../scripts/share_training.py"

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
