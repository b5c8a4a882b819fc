$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  auvpaper configuration (config.yaml). Every key is required in the merged configuration; an
  override file (snakemake --configfile, auvpaper --config) only lists the keys it changes.
type: object
additionalProperties: false
required: [sim, vehicle, current, sensors, world, formation, tasks, actions, rewards, termination,
           tracking_error, observation_scale, calibration, bench, ppo, networks, training,
           experts, demos, magail, methods, runs, bc, evaluation, delay_sweep, robustness,
           columns, layouts, roles, claims, variants, formations, draws, mechanism]

$defs:
  positive: {type: number, exclusiveMinimum: 0}
  nonneg: {type: number, minimum: 0}
  delay:
    type: number
    minimum: 0
    maximum: 10
    description: >-
      s, communication delay of the leader position to the follower (SPEC §6); the 10 s bound
      (25 control periods) is far beyond the paper's 1 s and bounds the position history
  pair:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  action:
    type: object
    additionalProperties: false
    required: [name, fin1, rotor]
    properties:
      name: {type: string, minLength: 1}
      fin1: {type: number, minimum: -0.7853981633974483, maximum: 0.7853981633974483,
             description: "Fin1 angle in rad; |Fin1| <= pi/4 (Eq. 8)"}
      rotor: {type: number, minimum: -510, maximum: 510,
              description: "rotor speed in rad/s; negative = ahead"}
  action_table:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/action"}
  layout_levels:
    type: array
    description: "the levels of a layout family's difficulty parameter, increasing"
    minItems: 1
    items: {type: number}
  obstacle:
    type: array
    description: "[x, y, radius] in m"
    items: {type: number}
    minItems: 3
    maxItems: 3
  ring:
    type: object
    additionalProperties: false
    required: [centre, radius, slots, cylinder_radius, open_slots]
    properties:
      centre: {$ref: "#/$defs/pair"}
      radius: {$ref: "#/$defs/positive"}
      slots: {type: integer, minimum: 1}
      cylinder_radius: {$ref: "#/$defs/positive"}
      open_slots: {type: array, items: {type: integer, minimum: 0}, uniqueItems: true}
  depth_range:
    type: array
    description: "[top, bottom] depths in m (down positive), top < bottom"
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
  prism:
    type: object
    description: "an obstacle with height: a vertical cylinder (size [radius]) or box (size [half x, half y])"
    additionalProperties: false
    required: [shape, centre, size]
    properties:
      shape: {enum: [cylinder, box]}
      centre: {$ref: "#/$defs/pair"}
      size: {type: array, minItems: 1, maxItems: 2, items: {$ref: "#/$defs/positive"}}
      depth: {$ref: "#/$defs/depth_range"}
  task:
    type: object
    additionalProperties: false
    properties:
      obstacles: {type: array, items: {$ref: "#/$defs/obstacle"}}
      rings: {type: array, items: {$ref: "#/$defs/ring"}}
  ppo_settings:
    type: object
    additionalProperties: false
    required: [gamma, gae_lambda, clip, updates_per_episode, minibatch_size, learning_rate,
               adam_eps, value_coef, entropy_coef, max_grad_norm, normalize_advantages,
               anneal_lr]
    properties:
      gamma: {type: number, minimum: 0, maximum: 1}
      gae_lambda: {type: number, minimum: 0, maximum: 1}
      clip: {type: number, exclusiveMinimum: 0, maximum: 1}
      updates_per_episode: {type: integer, minimum: 1}
      minibatch_size: {type: integer, minimum: 1}
      learning_rate: {type: number, exclusiveMinimum: 0, maximum: 1}
      adam_eps: {type: number, exclusiveMinimum: 0}
      value_coef: {type: number, minimum: 0}
      entropy_coef: {type: number, minimum: 0}
      max_grad_norm: {type: number, exclusiveMinimum: 0}
      normalize_advantages: {type: boolean}
      anneal_lr: {type: boolean, description: "linear learning-rate decay to 0 over the budget"}
  method:
    type: object
    additionalProperties: false
    required: [kind]
    properties:
      kind:
        type: string
        pattern: "^(ippo|mappo|magail|bc|[^:]+:[A-Za-z_][A-Za-z0-9_]*)$"
        description: "ippo | mappo | magail | bc | a plug-in 'module:function' or 'file.py:function'"
      ppo: {type: string, description: "a key of ppo (ippo, mappo and magail)"}
      init:
        type: string
        description: "a key of methods: the actors start from that method's final policy of the same seed (ippo, mappo, magail)"
      options: {type: object, description: "a plug-in's own settings (docs/methods.md)"}
      demos: {enum: [optimal, suboptimal]}
      sampling: {enum: [balanced, uniform]}
  return_pair:
    type: array
    description: "(leader, follower) mean returns"
    items: {type: number}
    minItems: 2
    maxItems: 2
  band:
    type: object
    additionalProperties: false
    required: [lower, upper, reward]
    properties:
      lower: {$ref: "#/$defs/nonneg"}
      upper: {$ref: "#/$defs/nonneg"}
      reward: {type: number}

properties:
  sim:
    type: object
    additionalProperties: false
    required: [control_period_s, physics_step_s, integrator]
    properties:
      control_period_s: {type: number, exclusiveMinimum: 0, maximum: 5}
      physics_step_s: {type: number, exclusiveMinimum: 0, maximum: 0.05,
                       description: "fixed physics step, <= 0.05 s (SPEC §3)"}
      integrator: {enum: [euler, midpoint, rk4]}

  vehicle:
    type: object
    additionalProperties: false
    required: [model, rho, mass, length, diameter, izz, added_mass, munk_factor, surge_drag,
               low_speed_damping, crossflow_cd, hull_lift, rudder, thruster, six_dof]
    properties:
      model: {enum: [planar, six_dof]}
      rho: {$ref: "#/$defs/positive"}
      mass: {$ref: "#/$defs/positive"}
      length: {$ref: "#/$defs/positive"}
      diameter: {$ref: "#/$defs/positive"}
      izz: {$ref: "#/$defs/positive"}
      added_mass:
        type: object
        additionalProperties: false
        required: [surge, sway, yaw]
        properties:
          surge: {$ref: "#/$defs/nonneg"}
          sway: {$ref: "#/$defs/nonneg"}
          yaw: {$ref: "#/$defs/nonneg"}
      munk_factor: {type: number, minimum: 0, maximum: 1}
      surge_drag: {$ref: "#/$defs/positive"}
      low_speed_damping:
        type: object
        additionalProperties: false
        required: [surge_time_s, sway_time_s, yaw_time_s, fade]
        properties:
          surge_time_s: {$ref: "#/$defs/positive"}
          sway_time_s: {$ref: "#/$defs/positive"}
          yaw_time_s: {$ref: "#/$defs/positive"}
          fade: {$ref: "#/$defs/nonneg"}
      crossflow_cd: {$ref: "#/$defs/nonneg"}
      hull_lift:
        type: object
        additionalProperties: false
        required: [coefficient, x]
        properties:
          coefficient: {$ref: "#/$defs/nonneg"}
          x: {type: number}
      rudder:
        type: object
        additionalProperties: false
        required: [count, area, lift_slope, x, stall_angle, limit, time_constant_s, fin1_sign]
        properties:
          count: {type: integer, minimum: 1}
          area: {$ref: "#/$defs/positive"}
          lift_slope: {$ref: "#/$defs/positive"}
          x: {type: number, exclusiveMaximum: 0, description: "behind the centre of gravity"}
          stall_angle: {type: number, exclusiveMinimum: 0, maximum: 1.5707963267948966}
          limit: {type: number, exclusiveMinimum: 0, maximum: 0.7853981633974483}
          time_constant_s: {$ref: "#/$defs/positive"}
          fin1_sign: {enum: [-1, 1, -1.0, 1.0]}
      thruster:
        type: object
        additionalProperties: false
        required: [k_t, time_constant_s, max_rotor]
        properties:
          k_t: {$ref: "#/$defs/positive"}
          time_constant_s: {$ref: "#/$defs/positive"}
          max_rotor: {$ref: "#/$defs/positive"}
      six_dof:
        type: object
        additionalProperties: false
        required: [ixx, iyy, added_mass, metacentric_height, roll_damping_ratio, heave_time_s,
                   pitch_time_s, elevator, depth, vertical_current, autopilot]
        properties:
          ixx: {$ref: "#/$defs/positive"}
          iyy: {$ref: "#/$defs/positive"}
          added_mass:
            type: object
            additionalProperties: false
            required: [heave, roll, pitch]
            properties:
              heave: {$ref: "#/$defs/nonneg"}
              roll: {$ref: "#/$defs/nonneg"}
              pitch: {$ref: "#/$defs/nonneg"}
          metacentric_height: {type: number, exclusiveMinimum: 0, maximum: 0.5,
                               description: "m; 0 or below: no passive roll and pitch stability"}
          roll_damping_ratio: {type: number, exclusiveMinimum: 0, maximum: 2}
          heave_time_s: {$ref: "#/$defs/positive"}
          pitch_time_s: {$ref: "#/$defs/positive"}
          elevator:
            type: object
            additionalProperties: false
            required: [count, area, lift_slope, x]
            properties:
              count: {type: integer, minimum: 1}
              area: {$ref: "#/$defs/positive"}
              lift_slope: {$ref: "#/$defs/positive"}
              x: {type: number, exclusiveMaximum: 0, description: "behind the centre of gravity"}
          depth: {type: number, exclusiveMinimum: 0}
          vertical_current: {type: number, minimum: -0.5, maximum: 0.5}
          autopilot:
            type: object
            additionalProperties: false
            required: [depth_gain, max_pitch, pitch_gain, rate_gain]
            properties:
              depth_gain: {$ref: "#/$defs/nonneg"}
              max_pitch: {type: number, exclusiveMinimum: 0, maximum: 0.7853981633974483}
              pitch_gain: {$ref: "#/$defs/nonneg"}
              rate_gain: {$ref: "#/$defs/nonneg"}

  current:
    type: object
    additionalProperties: false
    required: [speed_min, speed_max, initial_speed, mu, noise_amp, noise_reference_step_s]
    properties:
      speed_min: {$ref: "#/$defs/nonneg"}
      speed_max: {type: number, minimum: 0, maximum: 2.0,
                  description: "m/s; above ~2 m/s the vehicle (cruise 1.5 m/s) loses control"}
      initial_speed:
        type: array
        items: {$ref: "#/$defs/nonneg"}
        minItems: 2
        maxItems: 2
      mu: {type: number, minimum: 0, maximum: 1}
      noise_amp: {type: number, minimum: 0, maximum: 1}
      noise_reference_step_s: {$ref: "#/$defs/positive"}

  sensors:
    type: object
    additionalProperties: false
    required: [rays, span, sectors, range, range_noise_sigma, ray_dropout]
    properties:
      rays: {type: integer, minimum: 2}
      span: {type: number, exclusiveMinimum: 0, maximum: 3.141592653589793,
             description: "rad, total field of view centred on the heading (<= pi)"}
      sectors: {type: integer, minimum: 1}
      range: {$ref: "#/$defs/positive"}
      range_noise_sigma: {type: number, minimum: 0, maximum: 10,
                          description: "m, sigma of the Gaussian noise on each sector distance"}
      ray_dropout: {type: number, minimum: 0, maximum: 1,
                    description: "probability that a ray reports no hit at a control step"}

  world:
    type: object
    additionalProperties: false
    required: [x_goal, area, lookahead, start, time_limit_steps, delay_s, packet_loss]
    properties:
      x_goal: {type: number}
      area:
        type: object
        additionalProperties: false
        required: [x, y]
        properties:
          x: {$ref: "#/$defs/pair"}
          y: {$ref: "#/$defs/pair"}
      lookahead: {$ref: "#/$defs/positive"}
      start:
        type: object
        additionalProperties: false
        required: [leader, follower, heading, rotor]
        properties:
          leader: {$ref: "#/$defs/pair"}
          follower: {$ref: "#/$defs/pair"}
          heading: {type: number}
          rotor: {type: number, minimum: -510, maximum: 510}
      time_limit_steps: {type: integer, minimum: 1}
      delay_s: {$ref: "#/$defs/delay"}
      packet_loss: {type: number, minimum: 0, maximum: 1,
                    description: "probability that a leader-position update is lost at a step"}

  formation:
    type: object
    additionalProperties: false
    required: [followers, shape]
    properties:
      followers: {type: integer, minimum: 1, maximum: 16,
                  description: "followers in the column behind the leader"}
      shape: {enum: [column]}

  tasks:
    type: object
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/task"}
    propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}

  actions:
    type: object
    additionalProperties: false
    required: [leader, follower]
    properties:
      leader: {$ref: "#/$defs/action_table"}
      follower: {$ref: "#/$defs/action_table"}

  rewards:
    type: object
    additionalProperties: false
    required: [leader, follower, obstacle_bands, failure]
    properties:
      leader:
        type: object
        additionalProperties: false
        required: [heading_divisor, route_scale]
        properties:
          heading_divisor: {$ref: "#/$defs/positive"}
          route_scale: {$ref: "#/$defs/positive"}
      follower:
        type: object
        additionalProperties: false
        required: [heading_weight, heading_divisor, distance_target, distance_scale]
        properties:
          heading_weight: {type: number}
          heading_divisor: {$ref: "#/$defs/positive"}
          distance_target: {$ref: "#/$defs/positive"}
          distance_scale: {$ref: "#/$defs/positive"}
      obstacle_bands: {type: array, items: {$ref: "#/$defs/band"}}
      failure: {type: number}

  termination:
    type: object
    additionalProperties: false
    required: [leader_route_max, leader_heading_max, follower_distance, follower_heading_max,
               obstacle_min, vehicle_distance_min]
    properties:
      leader_route_max: {$ref: "#/$defs/positive"}
      leader_heading_max: {type: number, exclusiveMinimum: 0, maximum: 3.141592653589793}
      follower_distance: {$ref: "#/$defs/pair"}
      follower_heading_max: {type: number, exclusiveMinimum: 0, maximum: 3.141592653589793}
      obstacle_min: {$ref: "#/$defs/nonneg"}
      vehicle_distance_min: {$ref: "#/$defs/nonneg",
                             description: "two AUVs closer than this (m) both fail"}

  tracking_error:
    type: object
    additionalProperties: false
    required: [distance_target, distance_scale, heading_scale]
    properties:
      distance_target: {$ref: "#/$defs/positive"}
      distance_scale: {$ref: "#/$defs/positive"}
      heading_scale: {$ref: "#/$defs/positive"}

  observation_scale:
    type: object
    additionalProperties: false
    required: [leader_distance, follower_distance, angle, sector]
    properties:
      leader_distance: {$ref: "#/$defs/positive"}
      follower_distance: {$ref: "#/$defs/positive"}
      angle: {$ref: "#/$defs/positive"}
      sector: {$ref: "#/$defs/positive"}

  calibration:
    type: object
    additionalProperties: false
    required: [duration_s, fit_window_s]
    properties:
      duration_s: {type: number, minimum: 10}
      fit_window_s: {$ref: "#/$defs/positive"}

  bench:
    type: object
    additionalProperties: false
    required: [num_envs, steps, repeats]
    properties:
      num_envs: {type: array, minItems: 1, items: {type: integer, minimum: 1}}
      steps: {type: integer, minimum: 1}
      repeats: {type: integer, minimum: 1}

  ppo:
    type: object
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/ppo_settings"}
    propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}

  networks:
    type: object
    additionalProperties: false
    required: [hidden, activation]
    properties:
      hidden: {type: array, minItems: 1, items: {type: integer, minimum: 1}}
      activation: {enum: [relu, tanh]}

  training:
    type: object
    additionalProperties: false
    required: [num_envs, rollout_steps, device, matmul, log_every_s, task]
    properties:
      task: {type: string, description: "the task experts, their selection and
        demonstrations and every run train on (a key of tasks, or of three_d.tasks in the 3-D
        task); the paper's: original"}
      num_envs: {type: integer, minimum: 1}
      rollout_steps: {type: integer, minimum: 1}
      device: {type: string, pattern: "^(auto|cpu|cuda(:[0-9]+)?)$",
               description: "cpu (the default in config.yaml: the compiled kernels give the
                 pipeline's numbers), or an explicit auto (CUDA when present) or cuda[:N]"}
      matmul: {enum: [fp32, bf16],
               description: "the discriminators' update products: fp32 (the default, the
                 pipeline's numbers) or bf16 (fp32 weights, loss and Adam; fp32 again on a CPU
                 without bf16 hardware)"}
      log_every_s: {$ref: "#/$defs/positive"}

  experts:
    type: object
    additionalProperties: false
    required: [ppo, seeds, seeds_per_job, episodes, checkpoint_every, select_episodes,
               select_seed, pair_candidates, greedy, targets]
    properties:
      ppo: {type: string, description: "a key of ppo"}
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
        description: "training seeds of the expert replicates (one expert pair per seed)"
      seeds_per_job:
        oneOf:
          - {type: integer, minimum: 0}
          - {const: auto}
        description: "expert replicates trained together in one job; 0: all in one job; auto:
          split by the jobs that run at once (--cores), auvpaper.pipeline.jobs"
      episodes: {type: integer, minimum: 1}
      checkpoint_every: {type: integer, minimum: 1}
      select_episodes: {type: integer, minimum: 1}
      select_seed: {type: integer, minimum: 0}
      pair_candidates: {type: integer, minimum: 1}
      greedy: {type: boolean}
      targets:
        type: object
        additionalProperties: false
        required: [optimal, suboptimal]
        properties:
          optimal: {$ref: "#/$defs/return_pair"}
          suboptimal: {$ref: "#/$defs/return_pair"}

  demos:
    type: object
    additionalProperties: false
    required: [episodes, seed]
    properties:
      episodes: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0}

  magail:
    type: object
    additionalProperties: false
    required: [discriminator]
    properties:
      reward_form: {enum: [positive, negative, logit]}
      reward_epsilon: {type: number, minimum: 0, exclusiveMaximum: 0.5}
      discriminator:
        type: object
        additionalProperties: false
        required: [hidden, learning_rate, adam_betas, updates_per_episode, batch_size]
        properties:
          hidden: {type: array, minItems: 1, items: {type: integer, minimum: 1}}
          learning_rate: {type: number, exclusiveMinimum: 0, maximum: 1}
          adam_betas:
            type: array
            items: {type: number, minimum: 0, exclusiveMaximum: 1}
            minItems: 2
            maxItems: 2
          updates_per_episode: {type: integer, minimum: 1}
          batch_size: {type: integer, minimum: 2}

  methods:
    type: object
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/method"}
    propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}

  runs:
    type: object
    additionalProperties: false
    required: [seeds, episodes, checkpoint_every, seeds_per_job]
    properties:
      seeds: {type: array, minItems: 1, uniqueItems: true, items: {type: integer, minimum: 0}}
      episodes: {type: integer, minimum: 1}
      checkpoint_every: {type: integer, minimum: 1}
      seeds_per_job:
        oneOf:
          - {type: integer, minimum: 0}
          - {const: auto}
        description: "seeds trained together in one job (a seed batch); 0: all seeds in one job;
          auto: split by the jobs that run at once (--cores), auvpaper.pipeline.jobs"

  bc:
    type: object
    additionalProperties: false
    required: [epochs, minibatch_size, learning_rate, eval_episodes]
    properties:
      epochs: {type: integer, minimum: 1}
      minibatch_size: {type: integer, minimum: 1}
      learning_rate: {type: number, exclusiveMinimum: 0, maximum: 1}
      eval_episodes: {type: integer, minimum: 1}

  evaluation:
    type: object
    additionalProperties: false
    required: [episodes, seed, greedy, tasks]
    properties:
      episodes: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0}
      greedy: {type: boolean}
      tasks: {type: array, minItems: 1, uniqueItems: true, items: {type: string}}
      trace_dtype: {enum: [float32, float64]}

  delay_sweep:
    type: object
    additionalProperties: false
    required: [delays, episodes, seed, method]
    properties:
      delays: {type: array, minItems: 1, items: {$ref: "#/$defs/delay"}}
      episodes: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0}
      method: {type: string, description: "a key of methods"}

  robustness:
    type: object
    description: "final policies in perturbed worlds, one sweep at a time (auvpaper.pipeline.sweeps)"
    additionalProperties: false
    required: [episodes, seed, sweeps]
    properties:
      episodes: {type: integer, minimum: 1, description: "per value, task and run"}
      seed: {type: integer, minimum: 0}
      sweeps:
        type: object
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [values]
          properties:
            key: {type: string, description: "a numeric config key of the world, dotted"}
            perturbation: {enum: [current_speed, rudder_effectiveness]}
            values: {type: array, minItems: 1, items: {type: number}}
            trained: {$ref: "#/$defs/pair", description: "the range of values training saw"}

  columns:
    type: object
    description: "zero-shot columns: the one-follower policies with n followers (eval.columns)"
    additionalProperties: false
    required: [followers, episodes, seed]
    properties:
      followers:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1, maximum: 16}
      episodes: {type: integer, minimum: 1, description: "per length, task and run"}
      seed: {type: integer, minimum: 0}

  layouts:
    type: object
    description: "generated layouts, never used in training or tuning (auvpaper.sim.layouts)"
    additionalProperties: false
    required: [per_level, episodes, seed, region_x, corridor, margin, start_clearance,
               cylinder_radius, wall_spacing, max_draws, families]
    properties:
      per_level: {type: integer, minimum: 1, description: "layouts per family and level"}
      episodes: {type: integer, minimum: 1, description: "per layout and run"}
      seed: {type: integer, minimum: 0}
      region_x: {$ref: "#/$defs/pair", description: "m, where obstacles are placed"}
      corridor: {$ref: "#/$defs/positive", description: "m, half-width of the route region"}
      margin: {$ref: "#/$defs/nonneg", description: "m, the channel is vehicle.length + this"}
      start_clearance: {$ref: "#/$defs/nonneg"}
      cylinder_radius: {$ref: "#/$defs/positive"}
      wall_spacing: {$ref: "#/$defs/positive"}
      max_draws: {type: integer, minimum: 1}
      families:
        type: object
        additionalProperties: false
        minProperties: 1
        properties:
          forest:
            type: object
            additionalProperties: false
            required: [values, radius]
            properties:
              values: {$ref: "#/$defs/layout_levels", description: "cylinders per 1000 m^2"}
              radius: {$ref: "#/$defs/pair", description: "m, cylinder radii drawn in this range"}
          slalom:
            type: object
            additionalProperties: false
            required: [values, walls]
            properties:
              values: {$ref: "#/$defs/layout_levels",
                       description: "m, how far each wall reaches past the route"}
              walls: {type: integer, minimum: 1}
          wall:
            type: object
            additionalProperties: false
            required: [values, shift]
            properties:
              values: {$ref: "#/$defs/layout_levels",
                       description: "m, the gap's width between cylinder surfaces"}
              shift: {$ref: "#/$defs/nonneg"}
          dense_closure:
            type: object
            additionalProperties: false
            required: [values, open_per_side, shift, task]
            properties:
              values: {$ref: "#/$defs/layout_levels", description: "m, the ring's radius"}
              open_per_side: {type: integer, minimum: 1}
              shift: {$ref: "#/$defs/nonneg"}
              task: {type: string, description: "the task whose first ring is the template"}

  roles:
    type: object
    description: "which methods (keys of methods) the claims and figures compare"
    additionalProperties: false
    required: [imitation_optimal, imitation_suboptimal, baseline, ablation]
    properties:
      imitation_optimal: {type: string}
      imitation_suboptimal: {type: string}
      baseline: {type: string}
      ablation: {type: string}
      strong_baseline: {type: [string, "null"]}
      cloning: {type: [string, "null"]}

  claims:
    type: object
    additionalProperties: false
    required: [success_rate, follower_distance_error_m, table3_points, above_expert,
               comparable_margin, statistic, bootstrap]
    properties:
      success_rate: {type: number, minimum: 0, maximum: 1}
      follower_distance_error_m: {$ref: "#/$defs/positive"}
      table3_points: {type: number, exclusiveMinimum: 0, maximum: 1}
      above_expert: {$ref: "#/$defs/nonneg"}
      comparable_margin: {$ref: "#/$defs/positive"}
      statistic: {enum: [iqm, mean]}
      bootstrap:
        type: object
        additionalProperties: false
        required: [resamples, seed, confidence]
        properties:
          resamples: {type: integer, minimum: 100}
          seed: {type: integer, minimum: 0}
          confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      tasks:
        type: object
        additionalProperties: false
        required: [original, continuous, dense_closure]
        description: >-
          the study's task (a task; one not in evaluation.tasks leaves its parts open) in each
          of the paper's task roles; the
          claims judge these, the paper's numbers (C8) only where a role is the paper's task;
          original is the task trained on (training.task)
        properties:
          original: {type: string}
          continuous: {type: string}
          dense_closure: {type: string}
  variants:
    type: array
    uniqueItems: true
    description: >-
      study variant files (YAML overlays merged over this config; docs/variants.md):
      `snakemake variants` runs the whole study under each into results/variants/{stem}/
    items: {type: string, pattern: "\\.ya?ml$"}
  more_methods:
    type: string
    pattern: "\\.ya?ml$"
    description: >-
      methods beyond the paper's (a YAML overlay of methods, docs/methods.md): `snakemake
      methods` trains and evaluates them beside the nominal runs into results/methods/
  three_d_study:
    type: string
    pattern: "\\.ya?ml$"
    description: >-
      the study on the 3-D tasks (a YAML overlay like a variant's, docs/three_d.md): `snakemake
      three_d` runs the whole chain under it into results/three_d/ and sets its verdicts beside
      the nominal ones
  formations:
    type: array
    uniqueItems: true
    description: >-
      trained formation studies (YAML overlays like variants, docs/formations.md): `snakemake
      formations` runs the whole chain under each into results/formations/{stem}/
    items: {type: string, pattern: "\\.ya?ml$"}
  draws:
    type: object
    additionalProperties: false
    description: >-
      second draws of the study (README "A second draw"): `snakemake draws` runs the study's
      claims chain again under other seeds into results/draws/{k}/ and compares the draws
    required: [count, seed_step, rollout_seed_step]
    properties:
      count: {type: integer, minimum: 0}
      seed_step: {type: integer, minimum: 1}
      rollout_seed_step: {type: integer, minimum: 1}
  docs:
    type: object
    additionalProperties: false
    description: >-
      the runs `snakemake docs` compares this folder's with (docs/numerics.md): each the
      folder of another finished default run on the same machine kind, null for none
    properties:
      before: {type: [string, "null"]}
      bf16: {type: [string, "null"]}
  mechanism:
    type: object
    additionalProperties: false
    description: >-
      the hypothesis study of the dense-closure gap (docs/mechanism.md): `snakemake mechanism`
      plays every final policy in the dense closure under each level; not part of the default run
    required: [reproduces, episodes, seed, levels]
    properties:
      reproduces:
        type: object
        additionalProperties: false
        required: [magail_min, ippo_max, gap_low_min]
        properties:
          magail_min: {type: number, minimum: 0, maximum: 1}
          ippo_max: {type: number, minimum: 0, maximum: 1}
          gap_low_min: {type: number, minimum: -1, maximum: 1}
      episodes: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0}
      levels:
        type: object
        minProperties: 1
        additionalProperties:
          type: object
          additionalProperties: false
          required: [what, changes]
          properties:
            what: {type: string, minLength: 1}
            changes: {type: object}
            budget:
              type: number
              exclusiveMinimum: 0
              maximum: 1
              description: >-
                the share of training the played policies had: 1 (default) the final ones, else
                each run's first snapshot at or past that share of its episodes (IPPO and
                MAGAIL runs only: BC keeps none)
      more_seeds:
        type: object
        additionalProperties: false
        description: >-
          hypothesis 1, the draw at the paper's size: more seeds of IPPO and MAGAIL-optimal
          (the next after runs.seeds), played in the dense closure, and paper-sized studies
          (one expert, one or three seeds per method, `episodes` episodes) drawn from them
        required: [baseline, imitation_optimal, studies, episodes]
        properties:
          baseline: {type: integer, minimum: 0}
          imitation_optimal: {type: integer, minimum: 0}
          studies: {type: integer, minimum: 1}
          episodes: {type: integer, minimum: 1}
      retrained:
        type: object
        description: >-
          retrained levels: each an overlay of what the training reads, run as a study of its
          own that shares every nominal training job it does not change (docs/mechanism.md)
        additionalProperties:
          type: object
          additionalProperties: false
          required: [what, changes]
          properties:
            what: {type: string, minLength: 1}
            changes: {type: object, minProperties: 1}

  three_d:
    type: object
    description: "depth as a decision (SPEC §14): needs vehicle.model six_dof; off by default"
    additionalProperties: false
    required: [enabled, depth_rates, set_point, follower_offset, bottom, surface_min, bottom_min,
               depth_error_max, depth_divisor, depth_scale, elevations, tasks]
    properties:
      enabled: {type: boolean}
      depth_rates: {type: array, minItems: 1, uniqueItems: true,
                    items: {type: number, minimum: -2, maximum: 2}}
      set_point: {$ref: "#/$defs/depth_range"}
      follower_offset: {type: number, minimum: -20, maximum: 20}
      bottom: {$ref: "#/$defs/positive"}
      surface_min: {$ref: "#/$defs/nonneg"}
      bottom_min: {$ref: "#/$defs/nonneg"}
      depth_error_max: {$ref: "#/$defs/positive"}
      depth_divisor: {$ref: "#/$defs/positive"}
      depth_scale: {$ref: "#/$defs/positive"}
      elevations: {type: array, minItems: 1, items: {type: number, minimum: -90, maximum: 90}}
      delay_depth: {type: boolean, description: "the predecessor's depth reaches the follower
                    with its position (world.delay_s, world.packet_loss); false: at once"}
      obstacle_rise:
        type: [object, "null"]
        additionalProperties: false
        description: >-
          in training only (SPEC §14): the task's obstacles grow from their base to their place,
          at full height after `fraction` of the episode budget at `episode_steps` env steps each;
          absent: training plays the task as it stands
        required: [fraction, episode_steps]
        properties:
          fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
          episode_steps: {type: integer, minimum: 1}
      tasks:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [route_depth]
          properties:
            route_depth: {$ref: "#/$defs/positive"}
            like: {type: string, description: "a key of tasks: its obstacles stand surface to seabed"}
            prisms: {type: array, items: {$ref: "#/$defs/prism"}}
            rings:
              type: array
              items:
                type: object
                additionalProperties: false
                required: [centre, radius, slots, cylinder_radius, open_slots, open_depth]
                properties:
                  centre: {$ref: "#/$defs/pair"}
                  radius: {$ref: "#/$defs/positive"}
                  slots: {type: integer, minimum: 1}
                  cylinder_radius: {$ref: "#/$defs/positive"}
                  open_slots: {type: array, items: {type: integer, minimum: 0}, uniqueItems: true}
                  open_depth: {$ref: "#/$defs/depth_range"}
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
