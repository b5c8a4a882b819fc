# auvpaper: reproduction of Fang et al. (2022) as a Snakemake pipeline.
# Run everything:   snakemake --cores 2
# Reduced CI run:   snakemake --cores 2 --configfile tests/config-ci.yaml
# Study variants:   snakemake --cores 2 variants   (README "Study variants")
# Formations:       snakemake --cores 2 formations (README "Formations")
# Second draws:     snakemake --cores 2 draws      (README "A second draw")
# The 43 % gap:     snakemake --cores 2 mechanism  (docs/mechanism.md)
#   ... in a draw:  snakemake --cores 2 draws_paper_sized (docs/mechanism.md "In a draw")
# More methods:     snakemake --cores 2 methods    (docs/methods.md: MAPPO, MAGAIL from BC)
# Benchmarks:       snakemake --cores 2 bench      (results/bench/, alone on the machine)
# The docs:         snakemake --cores 2 docs       (README and docs/ from this folder's run)
# All logic lives in the installed package `auvpaper`; rules call thin scripts.

from snakemake.utils import min_version

min_version("9.0")


configfile: "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/study.smk"
include: "workflow/rules/variants.smk"
include: "workflow/rules/formations.smk"
include: "workflow/rules/three_d.smk"
include: "workflow/rules/methods.smk"
include: "workflow/rules/draws.smk"
include: "workflow/rules/mechanism.smk"
include: "workflow/rules/bench.smk"
include: "workflow/rules/docs.smk"


rule all:
    """Target (the default): the paper's study and today's cheap evaluations."""
    default_target: True
    input:
        rules.study.input,
