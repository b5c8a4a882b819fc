# Cluster profile: run the pipeline's jobs through Slurm (snakemake-executor-plugin-slurm, the
# `cluster` extra: pip install -e '.[cluster]'):
#   snakemake --profile profiles/slurm [--configfile F]
# from a login node, in a clone on a file system the compute nodes share, with the package
# installed in an environment they see. profiles/default/ applies too (rerun-incomplete,
# rerun triggers, failed logs). Every rule declares its own threads, mem_mb and runtime (measured,
# README "On a cluster"); this file holds only what is about the cluster.

executor: slurm
jobs: 50                      # Slurm jobs queued or running at once
keep-going: true              # a failed job does not stop the independent ones
retries: 1                    # one resubmission of a failed job (a node failure, preemption)
latency-wait: 60              # seconds to wait for an output to show up on the shared file system
max-status-checks-per-second: 1

# Account and partition are your cluster's, not the workflow's: put them here (a copy of this
# profile), or pass `--default-resources slurm_account=ACCOUNT slurm_partition=PARTITION` (which
# replaces this list as a whole; it holds only these two). Empty: the plugin tries the account of
# your last job and the cluster's default partition.
default-resources:
  slurm_account: ""
  slurm_partition: ""

# Small jobs (5-15 s each, README "On a cluster") would flood the scheduler one Slurm job each:
# group them (the runs' evaluations are one job per seed group already). `groups` names the
# group of each rule; `group-components` bundles that many independent jobs of a group into one
# Slurm job, which runs them with the CPUs it asks for (the group's largest layer, limited by
# `cores` below).
groups:
  evaluate_expert: evaluation
  delay_sweep: evaluation
  export_demos: demos
  calibration: simulator
  scenarios: simulator
group-components:
  evaluation: 4
  demos: 2
  simulator: 2
# CPUs one group job asks for: its jobs run one after another (three expert evaluations and the
# delay sweep: under a minute), so a group job starts wherever one CPU is free.
cores: 1

# Every rule declares its own threads, mem_mb and runtime (the training and evaluation rules
# scale them with the seeds of their group). To give a rule more (a slower cluster, a larger
# config) add it here, e.g. `set-resources: {train_magail_optimal_seeds1: {runtime: 120}}`;
# threads likewise with set-threads.

# Plugin options (--slurm-*).
slurm-init-seconds-before-status-checks: 20
slurm-keep-successful-logs: false
