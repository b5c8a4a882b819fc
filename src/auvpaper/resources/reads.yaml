# What each job reads of the configuration (auvpaper.pipeline.reads; docs/pipeline.md, "Rerun
# triggers"). A rule takes its entry, resolved against the config, as its param `reads`: an
# edit of a key listed here reruns the rule, an edit of any other key does not. The table is
# data, not code: editing it changes the params of the rules whose entries change, not the
# code digest of every rule. With AUVPAPER_CHECK_READS=1 a job that reads a key its entry
# does not list fails, naming the key and the line that read it (the test suite sets it).
#
# A path is dotted (`runs.episodes`; a section alone means all of it); `{name}` is filled from
# the rule (`methods.{method}`); `[key.path]` is the name held at that config path
# (`ppo[experts.ppo]` is `ppo.expert` when experts.ppo is `expert`); a trailing `?` lets the
# path be absent; `when=>path` reads `when` always and `path` only while `when` is true
# (`a=>b=>path`: `b` while `a` holds, `path` while both do); `section!key` is the section
# without that key.
# `@group` stands for the paths of a group below; `@environment` is the
# sections that define the environment (auvpaper.config.ENVIRONMENT_SECTIONS) and
# `@training_environment` the same with the one task the training chain sees.

groups:
  expert_training: [experts.ppo, experts.episodes, experts.checkpoint_every]
  # the training loop's settings; training.matmul only the discriminators' update reads
  rollouts: [training.num_envs, training.rollout_steps, training.device, training.log_every_s]
  run: ["@training_environment", "methods.{method}", "@rollouts", networks]
  ppo_run: ["@run", runs.episodes, runs.checkpoint_every, "ppo[methods.{method}.ppo]"]
  tables: [roles, methods, claims]
  # which expert replicate each run learned from (auvpaper.pipeline.study.run_replicates)
  replicates: [experts.seeds, methods]
  agents: [formation.followers]  # the agents of the formation (Config.agents)

entries:
  # the vehicle and the scenarios (sim.smk)
  calibration: [sim, vehicle, actions, calibration]
  vehicle_models: [sim, vehicle, calibration]
  scenarios: [tasks, world, formation]
  # the training chain (experts.smk, train.smk)
  train_expert: ["@training_environment", "@expert_training", "ppo[experts.ppo]", "@rollouts",
                 networks]
  select_experts: ["@training_environment", experts.select_episodes, experts.select_seed,
                   experts.pair_candidates, experts.greedy, experts.targets, networks]
  export_demos: ["@training_environment", demos, experts.greedy, networks]
  "train_run:ippo": ["@ppo_run"]
  "train_run:mappo": ["@ppo_run"]
  # an imitation run learns from the demonstrations of its expert replicate (study.expert_of)
  "train_run:magail": ["@ppo_run", magail, experts.seeds, training.matmul]
  "train_run:bc": ["@run", bc, experts.seeds]
  # a plug-in method (auvpaper.rl.methods): its spec and options, the budget, its demonstrations
  train_run: ["@run", runs.episodes, runs.checkpoint_every, experts.seeds]
  training_summary: [methods, runs.seeds, experts.seeds, "@agents"]
  # evaluation (evaluate.smk)
  evaluate_runs: ["@environment", evaluation, networks]
  evaluate_expert: ["@environment", evaluation, networks]
  evaluation_summary: [methods, experts.seeds]
  expert_summary: [experts.seeds, "@agents"]
  # the sweep plays the task trained on (the paper's original) in worlds that delay, so it
  # reads the 3-D task's delayed depth (auvpaper.pipeline.reads.DELAYED_DEPTH); the robustness
  # worlds (packet loss) and a mechanism level may too
  delay_sweep: ["@environment", "three_d.enabled=>three_d.delay_depth", training.task,
                delay_sweep, runs.seeds, evaluation.greedy, networks]
  # figures and tables (figures.smk)
  fig08: ["@tables", "@replicates", runs.seeds, "@agents"]
  scores: ["@tables"]
  table3: ["@tables", evaluation.tasks]
  fig14: [delay_sweep.method, claims.statistic, claims.bootstrap, experts.seeds,
          "methods[delay_sweep.method].kind"]
  claims: ["@tables", experts.seeds, delay_sweep.method]
  reference: [experts.seeds, runs.seeds]
  fig_episodes: ["@environment", roles, methods, evaluation.tasks]
  fig_three_d: ["@environment", roles, evaluation.tasks]
  benchmarks_table: []
  # robustness, columns, layouts, mechanism
  robustness_world: ["@environment", "three_d.enabled=>three_d.delay_depth",
                     "robustness.sweeps.{world}?", robustness.episodes, robustness.seed,
                     evaluation.tasks, evaluation.greedy, networks]
  robustness_tables: ["@environment", robustness, claims.bootstrap, claims.statistic, roles,
                      calibration, evaluation.tasks, "@replicates"]
  fig_robustness: [robustness.sweeps]
  column_length: ["@environment", columns.episodes, columns.seed, evaluation.tasks,
                  evaluation.greedy, networks]
  column_tables: [claims.bootstrap, evaluation.tasks, "@replicates"]
  fig_columns: [roles, tasks, world, "@agents"]  # the example trajectories' scenes
  layout_family: ["@environment", layouts.per_level, layouts.episodes, layouts.seed,
                  layouts.region_x, layouts.corridor, layouts.margin, layouts.start_clearance,
                  layouts.cylinder_radius, layouts.wall_spacing, layouts.max_draws,
                  "layouts.families.{family}", evaluation.greedy, networks]
  layout_tables: ["@environment", layouts, claims.bootstrap, claims.statistic, roles,
                  "@replicates"]
  fig_layouts: [roles, world, "@agents"]  # the example layouts' scenes
  # an evaluation-only level or a retrained one (rules mechanism_level, mechanism_retrained)
  mechanism_level: ["@environment", "three_d.enabled=>three_d.delay_depth",
                    "mechanism.levels.{level}?", "mechanism.retrained.{level}?",
                    mechanism.episodes, mechanism.seed, evaluation.greedy, networks]
  mechanism_table: [mechanism, claims.bootstrap, roles, runs.seeds, "@replicates"]
  mechanism_paper_sized: [mechanism.more_seeds, mechanism.episodes, mechanism.seed,
                          mechanism.reproduces, roles, "@replicates"]
  # across studies (variants.smk, formations.smk, draws.smk)
  claims_matrix: [claims.bootstrap]
  formations_comparison: [claims.bootstrap, "@replicates"]
  methods_table: [evaluation.tasks, claims.bootstrap, "@agents"]
  fig_methods: [claims.bootstrap, "@agents"]
  draws_table: []
  draws_paper_sized: []
  # the docs (docs.smk): the pages show every part of the study, so a block reads all of it;
  # writing the blocks into the pages reads none
  docs: []
  doc_block: [sim, vehicle, current, sensors, world, formation, tasks, actions, rewards,
              termination, tracking_error, observation_scale, calibration, bench, ppo, networks,
              training, experts, demos, magail, methods, runs, bc, evaluation, delay_sweep,
              robustness, columns, layouts, roles, claims, variants, draws, more_methods,
              formations, mechanism]
