# Methods beyond the paper's (config key more_methods, docs/methods.md): MAPPO and MAGAIL started
# from behaviour cloning, trained and evaluated beside the paper's methods as a module of
# workflow/study.smk with the methods of its file added, every path under results/methods/. Its
# jobs read the nominal study's experts, demonstrations and runs of the paper's methods in place
# (auvpaper.pipeline.variants.shared_training), so it trains only the new methods and running it
# changes no nominal file. `snakemake --cores 2 methods`; the default target does not run it.

from auvpaper.pipeline.variants import METHODS_PREFIX

if config.get("more_methods"):
    MORE_METHODS = read_variants([config["more_methods"]], config, key="more_methods")[0]
    load_study("more_methods",
               module_config(MORE_METHODS, shared_training(MORE_METHODS.config, config)),
               METHODS_PREFIX)

    rule methods_table:
        input:
            evaluation=f"{METHODS_PREFIX}/results/eval/summary.csv",
            training=f"{METHODS_PREFIX}/results/summary/training.csv",
        output:
            csv=f"{METHODS_PREFIX}/methods.csv",
            md=f"{METHODS_PREFIX}/methods.md",
        params:
            code=script_code("methods_table.py"),
            reads=job_reads("methods_table"),
            methods=list(MORE_METHODS.config["methods"]),
            new=[m for m in MORE_METHODS.config["methods"] if m not in config["methods"]],
        log:
            "logs/methods_table.log",
        localrule: True
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../scripts/methods_table.py"

    rule methods:
        input:
            rules.methods_table.output,
            f"{METHODS_PREFIX}/figures/scores.png",
