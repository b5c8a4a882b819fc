# One study: the whole chain, vehicle calibration to claims, for the config it is given. The
# Snakefile includes it for the nominal study and loads it again as a module for each variant
# (workflow/rules/variants.smk), its paths then prefixed with results/variants/{name}/.


include: "rules/common.smk"
include: "rules/sim.smk"
include: "rules/experts.smk"
include: "rules/train.smk"
include: "rules/evaluate.smk"
include: "rules/figures.smk"
include: "rules/robustness.smk"
include: "rules/columns.smk"
include: "rules/layouts.smk"


if STANDALONE:  # the nominal study and each draw: the mechanism's levels of its own policies

    include: "rules/mechanism_levels.smk"


rule study:
    """Target: every artifact of one study (the nominal one, or a derived study's module)."""
    input:
        FINAL_OUTPUTS,
        LAYOUT_OUTPUTS,  # the unseen layouts (rules/layouts.smk): part of the default run
