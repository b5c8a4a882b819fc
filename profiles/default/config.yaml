# Workflow profile: Snakemake loads profiles/default/ by itself for every run started in this
# folder (`snakemake --cores 2`), and also on top of a `--profile` such as profiles/slurm, where
# each key set here wins over the cluster profile's. So only settings that hold everywhere.
# Skip it with `--workflow-profile none`.

# After a crash (power loss, kill -9, out-of-memory kill) the jobs that were running left
# incomplete outputs: rerun them instead of stopping with "IncompleteFilesException". The lock a
# killed run leaves is removed by `auvpaper resume` (README "After a crash").
rerun-incomplete: true

# What makes a finished output out of date: its input files' times and contents, the rule's
# params (the config sections its code reads), its code (the script) and its software
# environment. This is Snakemake's default, written out because the pipeline relies on it.
rerun-triggers: [mtime, params, input, software-env, code]

# On a failure print the failed rule's log file (every rule writes one). A laptop run stops at
# the first failure (Snakemake's default; the cluster profile keeps going).
show-failed-logs: true
