# auvpaper: reproduction of Fang et al. (2022) as a Snakemake pipeline.
# Run everything:   snakemake --cores 2
# Reduced CI run:   snakemake --cores 2 --configfile tests/config-ci.yaml
# All logic lives in the installed package `auvpaper`; rules call thin scripts.

from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/sim.smk"
include: "workflow/rules/experts.smk"
include: "workflow/rules/train.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/robustness.smk"


rule all:
    default_target: True
    input:
        FINAL_OUTPUTS,
