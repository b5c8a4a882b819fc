# Methods beyond the paper's (config key more_methods, docs/methods.md): MAPPO and MAGAIL started
# from behaviour cloning, trained and evaluated beside the paper's methods as a module of
# workflow/study.smk with the methods of its file added, every path under results/methods/. Its
# jobs read the nominal study's experts, demonstrations and runs of the paper's methods in place
# (auvpaper.pipeline.derived.shared_training), so it trains only the new methods and running it
# changes no nominal file. `snakemake --cores 2 methods`; the default target does not run it.

from auvpaper.pipeline.derived import METHODS_PREFIX

if config.get("more_methods"):
    MORE_METHODS = read_variants([config["more_methods"]], config, key="more_methods")[0]
    MORE_SHARED = shared_training(MORE_METHODS.config, config)
    load_study("more_methods", module_config(MORE_METHODS, MORE_SHARED), METHODS_PREFIX)
    NEW_METHODS = [m for m in MORE_METHODS.config["methods"] if m not in config["methods"]]
    # the curves shown: the paper's IPPO and MAGAIL (optimal demonstrations), then the new ones
    SHOWN_METHODS = [config["roles"]["baseline"], config["roles"]["imitation_optimal"],
                     *NEW_METHODS]

    rule fig_methods:
        """The methods beyond the paper's drawn beside them: learning curves and scores."""
        input:
            curves=study_run_files(METHODS_PREFIX, MORE_SHARED, "curve.csv", SHOWN_METHODS),
            selections=[study_file(METHODS_PREFIX, f"{expert_dir(k)}/selection.csv",
                                   MORE_SHARED.experts)
                        for k in MORE_METHODS.config["experts"]["seeds"]],
            training=f"{METHODS_PREFIX}/results/summary/training.csv",
        output:
            png=f"{METHODS_PREFIX}/figures/curves.png",
            pdf=f"{METHODS_PREFIX}/figures/curves.pdf",
        params:
            code=script_code("fig_methods.py"),
            reads=job_reads("fig_methods"),
            methods=SHOWN_METHODS,
            new=NEW_METHODS,
        log:
            "logs/fig_methods.log",
        localrule: True
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../scripts/fig_methods.py"

    rule methods_table:
        """The methods table: normalised returns and success per task of every method, with CIs."""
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
            new=NEW_METHODS,
        log:
            "logs/methods_table.log",
        localrule: True
        threads: 1
        resources:
            **SMALL_JOB,
        script:
            "../scripts/methods_table.py"

    rule methods:
        """Target: the methods beyond the paper (config more_methods)."""
        input:
            rules.methods_table.output,
            rules.fig_methods.output,
            f"{METHODS_PREFIX}/figures/scores.png",
