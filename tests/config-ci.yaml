# Reduced configuration for CI: merged over config.yaml (snakemake --configfile, auvpaper --config).
# It changes sizes only: shorter calibration manoeuvres and smaller benchmarks.
calibration:
  duration_s: 60.0
  fit_window_s: 20.0
bench:
  num_envs: [1, 64]
  steps: 20
training:
  num_envs: 4
  rollout_steps: 16
  log_every_s: 5.0
experts:
  seeds: [0, 1]  # two replicates, trained as one group: every replicate code path
  seeds_per_job: 0  # one group at any --cores: the stacked path, and job names tests can name
  episodes: 60
  checkpoint_every: 10
  select_episodes: 4
demos:
  episodes: 16  # enough that some pairs see an obstacle (balanced sampling needs both groups)
runs:
  seeds: [1, 2]  # two seeds: a group per method, halves of one seed each, interval code paths
  seeds_per_job: 0  # one group at any --cores (auto: tests/test_workflow.py, on the default)
  episodes: 12
  checkpoint_every: 6
bc:
  epochs: 2
  eval_episodes: 2
methods:  # the example plug-in method (docs/methods.md) beside the built-in ones, end to end
  bc_quarter: {kind: "examples/bc_share.py:train", demos: optimal,
               options: {share: 0.25, epochs: 2, learning_rate: 1.0e-3, minibatch_size: 64}}
evaluation:
  episodes: 3
delay_sweep:
  episodes: 2
robustness:
  episodes: 2  # every sweep and value, two episodes per task and run
variants: [tests/variants/ci_six_dof.yaml, tests/variants/ci_closure.yaml]
# tiny variants: ci_six_dof trains its whole chain, ci_closure shares all of the training (the
# mechanism's retrained levels share all but the MAGAIL runs; the draws and the formations
# train whole chains too)
columns:
  followers: [1, 2, 3]
  episodes: 2  # two episodes per length, task and run
layouts:  # every family at two levels, two layouts each, one episode per layout and run
  per_level: 2
  families:
    forest: {values: [1.0, 4.0]}
    slalom: {values: [0.0, 9.0]}
    wall: {values: [8.0, 16.0]}
    dense_closure: {values: [14.0, 20.0]}
formations: [tests/formations/ci_column2.yaml]  # a tiny trained two-follower formation
three_d_study: tests/studies/ci_three_d.yaml  # the study on the 3-D tasks, tiny
mechanism:
  episodes: 2  # every level, two dense-closure episodes per run
  more_seeds: {baseline: 1, imitation_optimal: 1, studies: 200, episodes: 100}
  retrained: {reward_logit: null}  # one retrained level (null drops an entry): reward_negative
