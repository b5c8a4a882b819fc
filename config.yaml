# auvpaper: configuration of the reproduction of Fang et al. (2022), Ocean Engineering 262, 112182.
# Every value is validated against workflow/schemas/config.schema.yaml (by the Snakefile and by
# auvpaper.config.load_config). Another file given with `snakemake --configfile F` or
# `auvpaper ... --config F` is deep-merged over this one, so it only needs the keys it changes
# (see tests/config-ci.yaml). References: docs/spec.md (SPEC, the § numbers below) and
# docs/dynamics.md §6 ("the sheet"), copies of the project's specification and sourced notes.

sim:
  control_period_s: 0.4      # SPEC §3 / E10: the paper gives none; 0.4 s puts expert returns near ~200
  physics_step_s: 0.05       # sheet §6.2: dt <= 0.05 s (8 physics steps per control period)
  integrator: midpoint       # midpoint: 2nd-order Runge-Kutta on (u, v, r), exact exponential
                             # actuator lags (forces see their mean over the step); euler: one
                             # evaluation (misses the 5 cm target below by ~6x); rk4: 4 evaluations.
                             # tests/test_dynamics.py checks midpoint@0.05 s against rk4@0.005 s.

vehicle:                     # Sailfish 210, planar 3-DOF Fossen model (SPEC §3, sheet §6)
  model: planar              # planar: the study's 3-DOF model; six_dof: Fossen's 6-DOF equations
                             # with a depth autopilot on the elevators (SPEC §13, docs/vehicle.md),
                             # the keys of six_dof below added; policies see the planar projection
  rho: 1026.0                # kg/m^3, sea water (PVS)
  mass: 72.0                 # kg, paper §2.3; neutrally buoyant
  length: 2.3                # m, paper
  diameter: 0.21             # m, paper
  izz: 24.0                  # kg m^2, k_z = 0.25 L convention (sheet §6.2)
  added_mass:                # positive magnitudes: A11 = -X_udot, A22 = -Y_vdot, A66 = -N_rdot
    surge: 2.0               # kg, Lamb k1*m = 1.3 plus fins (sheet)
    sway: 75.0               # kg, Lamb k2*m = 69.5 plus ~8 % fins (sheet)
    yaw: 20.0                # kg m^2, k'*I_spheroid = 17.3 plus fins (sheet)
  munk_factor: 0.5           # share of the ideal-fluid Munk moment (A22 - A11) u v kept (sheet: 0.5)
  surge_drag: 7.1            # kg/m, -X_u|u|: Cd 0.40 on frontal area 0.0346 m^2 (sheet)
  low_speed_damping:         # -(m + A_ii)/T_i * exp(-fade * U) * nu_i, PVS form (sheet)
    surge_time_s: 20.0       # s, PVS T_surge (sheet)
    sway_time_s: 20.0        # s, PVS T_sway (sheet)
    yaw_time_s: 5.0          # s, PVS old T_yaw (sheet)
    fade: 3.0                # 1/(m/s); negligible at cruise, keeps the vehicle stable near rest
  crossflow_cd: 1.1          # hull cross-flow drag, strip theory over +-L/2 with width D (sheet);
                             # integrated in closed form (the limit of infinitely many strips)
  hull_lift:
    coefficient: 1.2         # c_ydbeta, Y = -1/2 rho D^2 c u v (Prestero, sheet)
    x: -0.55                 # m, centre of pressure, N = x * Y (Prestero -0.24 L, sheet)
  rudder:                    # the two vertical fins Fin1/Fin3 (mirror-mounted, one command)
    count: 2                 # two vertical rudders (paper §2.3)
    area: 0.010              # m^2 each; REMUS/LAUV fins scaled by diameter^2 (sheet)
    lift_slope: 3.0          # 1/rad (LAUV, ECA allocator, Prestero: 3.0-3.12)
    x: -1.05                 # m, tail position
    stall_angle: 0.40        # rad, cap on the local angle of attack (sheet)
    limit: 0.7853981633974483  # rad, pi/4, paper Eq. 8
    time_constant_s: 0.1     # first-order servo lag (PVS, ECA A9: 0.1 s)
    fin1_sign: -1.0          # rudder angle = fin1_sign * Fin1: the tables' "turn left" rows have
                             # Fin1 < 0 and must turn counter-clockwise (SPEC §3)
  thruster:
    k_t: 1.8e-4              # N/(rad/s)^2, thrust = -k_t w|w|, negative w = ahead (UUV Sim Basic, E6)
    time_constant_s: 0.1     # rotor lag (ECA A9 0.1 s)
    max_rotor: 510.0         # rad/s, where the steady speed is 5 kn = 2.57 m/s (paper's max speed)
  six_dof:                   # read only when model is six_dof (docs/vehicle.md: every source)
    ixx: 0.32                # kg m^2, roll inertia: prolate spheroid (2/5) m (D/2)^2 (PVS)
    iyy: 24.0                # kg m^2, pitch inertia: izz (an axisymmetric hull)
    added_mass:              # positive magnitudes, as vehicle.added_mass
      heave: 75.0            # kg, = sway (axisymmetric)
      roll: 0.096            # kg m^2, 0.3 ixx (PVS)
      pitch: 20.0            # kg m^2, = yaw (axisymmetric)
    metacentric_height: 0.02 # m, centre of buoyancy above the centre of gravity (PVS REMUS z_g)
    roll_damping_ratio: 0.3  # linear roll damping as a ratio of critical (PVS zeta_roll)
    heave_time_s: 20.0       # s, low-speed linear heave damping, as sway_time_s
    pitch_time_s: 5.0        # s, low-speed linear pitch damping, as yaw_time_s
    elevator:                # the two horizontal fins (paper §2.3), as the rudders; servo lag,
      count: 2               # limit and stall angle of vehicle.rudder
      area: 0.010            # m^2 each
      lift_slope: 3.0        # 1/rad
      x: -1.05               # m, tail position
    depth: 5.0               # m, the depth every vehicle starts at and holds (chosen: the paper
                             # gives none; far from surface and bottom, which are not modelled)
    vertical_current: 0.0    # m/s, a constant upward current added to the horizontal field (0: none)
    autopilot:               # elevator = pitch_gain (pitch_ref - pitch) - rate_gain pitch rate,
      depth_gain: 0.3        # rad/m: pitch_ref = depth_gain (depth - depth_ref), nose up when deep,
      max_pitch: 0.35        # rad, capped at +-20 deg
      pitch_gain: 2.0        # rad/rad
      rate_gain: 1.0         # rad/(rad/s)

current:                     # bounded Gauss-Markov speed, UUV Simulator form (SPEC §2, sheet §2.4, E7)
  speed_min: 0.0             # m/s
  speed_max: 0.3             # m/s, a fifth of cruise: the vehicle keeps control (E7; sheet suggests <= 0.5)
  initial_speed: [0.0, 0.2]  # m/s, uniform draw per episode
  mu: 0.02                   # 1/s, reversion rate towards 0 (sheet suggests 0.01-0.05)
  noise_amp: 0.005           # m/s per reference step, uniform(-0.5, 0.5) increments
  noise_reference_step_s: 0.002  # UUV Simulator's physics step; noise scaled by sqrt(dt / this)
                             # the direction is drawn uniformly per episode and held

sensors:                     # rangefinders (SPEC §4, paper §4.2)
  rays: 600                  # M
  span: 2.0943951023931953   # rad, S = 2 pi / 3, centred on the heading
  sectors: 6                 # q; sector 1 is the right-most
  range: 25.0                # m
  range_noise_sigma: 0.0     # m, Gaussian noise added to each observed sector distance, clipped to
                             # [0, range] (SPEC §12; 0: off, the paper's noise-free sensor)
  ray_dropout: 0.0           # probability that a ray misses (reports no hit) at a control step
                             # (SPEC §12; 0: off)

world:                       # SPEC §2
  x_goal: 150.0              # m, end of the route y = 0 (E2)
  area:                      # task area Omega (E2)
    x: [0.0, 150.0]
    y: [-30.0, 30.0]
  lookahead: 15.0            # m, look-ahead point c ahead of the leader's projection on the route
  start:                     # E1: the paper swaps them; a follower ahead of its leader fails at once
    leader: [15.0, 0.0]
    follower: [1.0, 0.0]
    heading: 0.0             # rad, both along +x
    rotor: -300.0            # rad/s; both start at the steady straight speed of this rotor setting
  time_limit_steps: 450      # control steps (SPEC §3): a truncation, not a termination
  delay_s: 0.0               # s, communication delay of the leader position to the follower (SPEC §6)
  packet_loss: 0.0           # probability that the follower's update of the leader position is lost
                             # at a control step; it keeps the last one received (SPEC §12; 0: off)

formation:                   # SPEC §12: a leader and a column of n followers (1: the paper's setting)
  followers: 1               # n; follower i's predecessor (its reference, with the paper's
                             # follower observation, reward and failures) is vehicle i - 1
  shape: column              # the one shape: follower i starts at leader + i * (follower - leader)
                             # of world.start, and the area's back edge moves back by (n - 1)
                             # such spacings so that the column starts inside it

tasks:                       # obstacle layouts (SPEC §2, E8); "obstacles" as [x, y, radius] in m,
                             # "rings" are circles of equally spaced cylinders with some slots empty
  original:
    obstacles: [[66.0, -2.5, 1.5], [80.0, 20.0, 1.5], [118.0, -20.0, 1.5], [132.0, 2.5, 1.5]]
  continuous:                # every 20 m from x = 40 to 140 on the route, alternating -2.5 / +2.5
    obstacles: [[40.0, -2.5, 1.5], [60.0, 2.5, 1.5], [80.0, -2.5, 1.5],
                [100.0, 2.5, 1.5], [120.0, -2.5, 1.5], [140.0, 2.5, 1.5]]
  dense_closure:             # circle r = 20 m around (85, 0), 32 slots; slot k at angle 2 pi k / 32
    rings:                   # from +x; slots 31, 0, 1 (x = 105) and 15, 16, 17 (x = 65) left open
      - centre: [85.0, 0.0]
        radius: 20.0
        slots: 32
        cylinder_radius: 1.5
        open_slots: [31, 0, 1, 15, 16, 17]

actions:                     # Tables 1 and 2: Fin1 in rad, rotor speed in rad/s (negative = ahead, E6)
  leader:
    - {name: turn left 1, fin1: -0.25, rotor: -300.0}
    - {name: turn left 2, fin1: -0.364, rotor: -300.0}
    - {name: straight, fin1: 0.0, rotor: -300.0}
    - {name: turn right 1, fin1: 0.25, rotor: -300.0}
    - {name: turn right 2, fin1: 0.364, rotor: -300.0}
  follower:
    - {name: turn left 1, fin1: -0.25, rotor: -250.0}
    - {name: turn left 2, fin1: -0.25, rotor: -350.0}
    - {name: turn left 3, fin1: -0.364, rotor: -250.0}
    - {name: turn left 4, fin1: -0.364, rotor: -350.0}
    - {name: straight 1, fin1: 0.0, rotor: -250.0}
    - {name: straight 2, fin1: 0.0, rotor: -350.0}
    - {name: turn right 1, fin1: 0.25, rotor: -250.0}
    - {name: turn right 2, fin1: 0.25, rotor: -350.0}
    - {name: turn right 3, fin1: 0.364, rotor: -250.0}
    - {name: turn right 4, fin1: 0.364, rotor: -350.0}

rewards:                     # evaluation rewards, paper §4.3 (SPEC §5)
  leader:                    # Eq. 15: -|a_L| / heading_divisor + |1 - g_L / route_scale|
    heading_divisor: 3.14    # as printed
    route_scale: 30.0
  follower:                  # Eq. 19: -heading_weight |a_F| / heading_divisor + |1 - |g_F - target| / scale|
    heading_weight: 3.0
    heading_divisor: 3.14
    distance_target: 15.0
    distance_scale: 10.0
  obstacle_bands:            # Eq. 16 / 20: reward when lower < d <= upper
    - {lower: 5.0, upper: 8.0, reward: -2.0}
    - {lower: 2.0, upper: 5.0, reward: -4.0}
  failure: -200.0            # Eq. 17 / 21, for the agent's own terminating condition

termination:                 # paper §4.2 (SPEC §5)
  leader_route_max: 30.0     # m, fail when g_L >= this
  leader_heading_max: 3.141592653589793  # rad, |a_L| >= pi (E5: kept as printed)
  follower_distance: [5.0, 25.0]         # m, fail when g_F < 5 or g_F > 25
  follower_heading_max: 1.0471975511965976  # rad, |a_F| >= pi / 3
  obstacle_min: 2.0          # m, fail when d <= this
  vehicle_distance_min: 2.0  # m, two AUVs closer than this both fail (SPEC §12; the obstacle bound;
                             # with one follower g_F < 5 ends the episode first)

tracking_error:              # Eq. 22: ((g_F - target) / scale)^2 + (a_F / heading_scale)^2
  distance_target: 15.0
  distance_scale: 10.0
  heading_scale: 1.0471975511965976  # pi / 3

observation_scale:           # policies see raw / scale (SPEC §4); HDF5 keeps raw values
  leader_distance: 30.0      # g_L / 30 (the failure bound)
  follower_distance: 25.0    # g_F / 25 (the far failure bound)
  angle: 3.141592653589793   # a / pi (SPEC §4). pi/3 (the follower's failure bound) was tried
                             # for the follower expert: same returns (docs/learning.md, "Experts, as measured")
  sector: 25.0               # d_k / range

calibration:                 # `auvpaper calibrate` and rule calibration
  duration_s: 120.0          # simulated time per manoeuvre; steady state is reached within ~40 s
  fit_window_s: 40.0         # the last part of each manoeuvre is averaged for speed, radius

bench:
  num_envs: [1, 64, 1024, 4096]
  steps: 200
  repeats: 3                 # passes of every case, interleaved; the median pass is reported

# ----------------------------------------------------------------------------- learning
# The paper fixes gamma, lambda, clip and the update schedule (§4.2); everything else (E9) is
# chosen here, with the reason beside it.
ppo:                         # named PPO settings; a run picks one by name
  paper:                     # the paper's IPPO (§4.2): the IPPO baseline and MAGAIL use these
    gamma: 0.99              # paper
    gae_lambda: 1.0          # paper
    clip: 0.05               # paper
    updates_per_episode: 9   # paper: 9 policy/value updates per episode of experience
    minibatch_size: 128      # paper: 128 pairs per update
    learning_rate: 3.0e-4    # Adam default of CleanRL / SB3 (not given in the paper)
    adam_eps: 1.0e-5         # CleanRL / SB3 PPO
    value_coef: 0.5          # c1 of Eq. 13 (CleanRL / SB3)
    entropy_coef: 0.01       # c2 of Eq. 13 (CleanRL; keeps early exploration)
    max_grad_norm: 0.5       # per network (each actor, each critic), CleanRL / SB3 value
    normalize_advantages: true  # per minibatch (CleanRL)
    anneal_lr: false         # keep the learning rate constant (the paper states no schedule)
  expert:                    # common PPO settings (SPEC §7): the experts use these
    gamma: 0.99
    gae_lambda: 0.95         # CleanRL / SB3 default; lambda 1.0 gives high-variance advantages
    clip: 0.2                # CleanRL / SB3 default; the paper's 0.05 learns slowly (SPEC §7)
    updates_per_episode: 9
    minibatch_size: 128
    learning_rate: 3.0e-4
    adam_eps: 1.0e-5
    value_coef: 0.5
    entropy_coef: 0.001      # 0.01 keeps the follower's steering noisy (heading term of Eq. 19)
    max_grad_norm: 0.5
    normalize_advantages: true
    anneal_lr: true          # linear decay to 0 over the budget (CleanRL default): sharper policies

networks:
  hidden: [64, 64]           # two hidden layers of 64 (CleanRL / SB3 MlpPolicy); the task is small
  activation: relu           # torch.tanh is ~5x slower than NumPy's on this CPU build; ReLU is fast

training:
  num_envs: 16               # parallel episodes per rollout (SPEC §7 prototype: 16)
  rollout_steps: 32          # control steps per rollout; 16 x 32 = 512 pairs, ~2 episodes
  device: cpu                # cpu: the compiled kernels, the pipeline's numbers; auto (CUDA
                             # when present) or cuda[:N] run the torch reference paths instead
  matmul: fp32               # the discriminators' update products: fp32 (the compiled kernel) or
                             # bf16 (torch autocast; fp32 on a CPU without amx_bf16/avx512_bf16):
                             # ~1.1x on MAGAIL on a Zen 5, and another draw (CHANGELOG.md)
  log_every_s: 15.0          # progress line period in a rule's log
  task: original             # what experts (and their selection and demonstrations) and every
                             # run train on; the paper's original task (SPEC §7)

experts:                     # SPEC §7: IPPO on the evaluation rewards, original task
  ppo: expert                # which ppo settings
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]  # ten independent expert replicates, one per imitation
                             # seed (docs/evaluation.md "The design"): imitation run s learns from
                             # seeds[s % 10], so an expert with its seed is one independent unit
  seeds_per_job: auto        # replicates trained together per job; auto: one job per core given
                             # (--cores 2: {0..4} and {5..9}; 16: one each), auvpaper.pipeline.jobs
  episodes: 20000            # training budget in finished episodes (~9 min on one core here); the
                             # best follower snapshots at ~12-19k (a 10k run: 189 at best)
  checkpoint_every: 250      # episodes between policy snapshots (candidates for selection)
  select_episodes: 200       # episodes per candidate (s.e. of a mean ~1.1; ~1 min for all)
  select_seed: 500           # rollout seed of the selection episodes (not the training episodes)
  pair_candidates: 3         # best snapshots per agent whose pairs are rolled out jointly (3 x 3)
  greedy: false              # actions sampled from the policy (false) or its arg-max (true)
  targets:                   # mean returns to select (leader, follower), SPEC §7
    optimal: [200.0, 200.0]
    suboptimal: [180.0, 150.0]

demos:
  episodes: 100              # demonstration episodes per file
  seed: 1000                 # first episode seed of the demonstration rollouts

magail:                      # Algorithm 1 (SPEC §7)
  discriminator:
    hidden: [128, 128]       # the original MAGAIL code's 2 x 128 (ReLU)
    learning_rate: 3.0e-4    # Adam (the paper names Adam, not its settings)
    adam_betas: [0.9, 0.999] # Adam defaults
    updates_per_episode: 3   # paper: 3 discriminator updates per episode
    batch_size: 256          # paper: 256 policy pairs and 256 expert pairs per update
  reward_form: positive      # the policy's reward from D: positive -log(1-D) (Eq. 11, >= 0: every
                             # step alive pays), negative log D (<= 0), logit log D - log(1-D)
  reward_epsilon: 0.0        # D clipped to [eps, 1 - eps] for every form; 0: none (each form is
                             # computed from D's logit, finite without a clip)

methods:                     # the training runs of Fig 8 and beyond; kind: ippo | magail | bc
  magail_optimal: {kind: magail, demos: optimal, sampling: balanced, ppo: paper}
  magail_suboptimal: {kind: magail, demos: suboptimal, sampling: balanced, ppo: paper}
  magail_uniform: {kind: magail, demos: optimal, sampling: uniform, ppo: paper}  # ablation, C11
  ippo: {kind: ippo, ppo: paper}            # the paper's baseline
  ippo_tuned: {kind: ippo, ppo: expert}     # the experts' settings: a strong baseline
  bc: {kind: bc, demos: optimal}            # behaviour cloning, the simplest imitation baseline

runs:
  seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]  # ten seeds per method (SPEC §8; the paper: three)
  episodes: 3000             # training budget per run in episodes (IPPO and MAGAIL alike)
  checkpoint_every: 1000     # episodes between snapshots (and resume points)
  seeds_per_job: auto        # seeds trained together in one job (a seed batch); 0: all in one;
                             # auto: by --cores (2: one job per method; 16: five per MAGAIL method)

bc:
  epochs: 30                 # passes over the demonstrations
  minibatch_size: 256
  learning_rate: 1.0e-3      # Adam; BC is a supervised problem and converges in seconds
  eval_episodes: 20          # evaluation episodes after each epoch (its learning curve)

evaluation:                  # final policies on the three tasks (SPEC §8, Table 3)
  episodes: 100              # paper: 100 episodes per task per algorithm
  seed: 2000                 # rollout seed: the same episodes (currents) for every method
  greedy: false              # actions sampled from the policies (written into every output)
  tasks: [original, continuous, dense_closure]
  trace_dtype: float32       # evaluation traces' floats (the demonstrations stay float64): half
                             # the size of results/; the metrics are computed before writing

delay_sweep:                 # SPEC §6, Fig 14: MAGAIL-optimal policies with delayed leader positions
  delays: [0.0, 0.2, 0.6, 1.0]  # s, the paper's
  episodes: 100              # per delay and seed
  seed: 3000                 # rollout seed: the same episodes at every delay
  method: magail_optimal

robustness:                  # SPEC §12: every method's final policies (all seeds) on the evaluation
                             # tasks in perturbed worlds, one sweep at a time around the nominal world
  episodes: 16               # per value, task and run: 10 seeds x 3 tasks x 16 = 480 episodes per
                             # method and value; the binomial part of a success rate's 95 % CI over
                             # seeds is +-0.036 at 80 %. Costs <= 1.5 min on 2 cores (docs/robustness.md)
  seed: 4000                 # rollout seed: the same episodes for every method, value and task
  sweeps:                    # name: {key: a numeric config key of the world, or perturbation: one
                             # of auvpaper.sweeps.PERTURBATIONS; values: increasing, with the
                             # nominal one; trained: [lo, hi] the values training saw, default the
                             # nominal alone; values outside it are flagged as extrapolation}
    current_speed: {perturbation: current_speed, values: [0.0, 0.15, 0.3, 0.45, 0.6],
                    trained: [0.0, 0.3]}  # m/s, max and initial speed together (training: <= 0.3)
    rudder_effectiveness: {perturbation: rudder_effectiveness,
                           values: [0.2, 0.6, 1.0, 1.4, 3.0]}  # x lift slope. The Munk moment
                             # sets most of the turn: x 0.6 .. 1.4 moves the radius at Fin1 0.364
                             # only from 7.3 to 6.5 m (nominal 6.8), so 0.2 (8.7 m) and 3.0 (6.0 m)
                             # widen it (results/robustness/turning_radius.csv)
    range_noise: {key: sensors.range_noise_sigma, values: [0.0, 0.25, 0.5, 1.0]}  # m
    ray_dropout: {key: sensors.ray_dropout, values: [0.0, 0.05, 0.1, 0.2]}
    packet_loss: {key: world.packet_loss, values: [0.0, 0.1, 0.25, 0.5]}
    control_period: {key: sim.control_period_s, values: [0.3, 0.35, 0.4, 0.45, 0.5]}  # s

columns:                     # docs/formations.md: zero-shot columns, the final one-follower policies (all
                             # methods and seeds) with the follower network copied to every position
  followers: [1, 2, 3, 4]    # column lengths n (formation.followers of each evaluation)
  episodes: 12               # per length, task and run: 10 seeds x 3 tasks x 12 = 360 episodes per
                             # method and length (docs/formations.md gives the cost and CI widths)
  seed: 5000                 # rollout seed: the same episodes for every method and length

layouts:                     # SPEC §12, docs/robustness.md: generated layouts, never used in training or
                             # tuning; `snakemake --cores 2 layouts` (not part of the default run).
                             # Each layout is drawn from (seed, family, level, index) and redrawn
                             # from the same stream until passable (auvpaper.sim.layouts)
  per_level: 30              # layouts per family and level
  episodes: 1                # per layout and run: 30 layouts x 10 seeds = 300 episodes per method
                             # and level (the same episodes for every method)
  seed: 6000                 # generator and rollout seed
  region_x: [35.0, 140.0]    # m, where obstacles are placed: ahead of the starts, before the goal
  corridor: 20.0             # m, the route region |y| <= corridor must hold a channel ...
  margin: 1.0                # m, ... vehicle.length + margin wide beyond termination.obstacle_min,
                             # from every start to x_goal
  start_clearance: 10.0      # m, no obstacle surface closer than this to any vehicle's start
  cylinder_radius: 1.5       # m, of the walls and slaloms (the tasks' cylinders)
  wall_spacing: 3.9          # m, between a wall's cylinder centres (the dense-closure ring's 3.93):
                             # a 0.9 m hole, impassable
  max_draws: 100             # draws per layout; a level that never passes is an error
  families:                  # values: the levels of the family's difficulty parameter, increasing
    forest: {values: [1.0, 2.0, 3.0, 4.0, 5.0], radius: [1.0, 2.0]}  # cylinders per 1000 m^2 of
                             # the route region (105 m x 40 m: 4 ... 21 cylinders), radii drawn
    slalom: {values: [0.0, 3.0, 6.0, 9.0, 12.0], walls: 3}  # m, how far each wall (from the area's
                             # edge, sides alternating) reaches past the route
    wall: {values: [8.0, 9.0, 10.0, 12.0, 16.0], shift: 5.0}  # m, the one gap's width between
                             # cylinder surfaces (smaller: harder); its centre drawn in +-shift
    dense_closure: {values: [14.0, 15.5, 17.0, 18.5, 20.0], open_per_side: 3, shift: 2.0,
                    task: dense_closure}  # m, ring radius (smaller: narrower openings); the
                             # task's ring otherwise (32 slots, 3 open per side), centre drawn
                             # in +-shift; at 20 m with shift 0 it is the task itself

roles:                       # which methods (keys of methods) the claims, Table 3 and figures compare
  imitation_optimal: magail_optimal      # "MAGAIL" of the paper (Fig 8-14, Table 3)
  imitation_suboptimal: magail_suboptimal  # Fig 8, C3, C4
  baseline: ippo                         # the paper's IPPO
  ablation: magail_uniform               # C11: original MAGAIL's uniform expert sampling
  strong_baseline: ippo_tuned            # extra Fig 8: IPPO with the experts' settings
  cloning: bc                            # extra Fig 8: behaviour cloning

claims:                      # thresholds of the claims table (SPEC §11) and its intervals
  success_rate: 0.95         # C5, C10 "completes the task": at most 1 failure in 20, the paper's
                             # 96 % dense-closure rate being its lowest "success"
  follower_distance_error_m: 2.0  # C5 "keeps about 15 m": mean |g_F - 15| below 2 m, the width
                             # of the follower reward's near band (|1 - g_F/15| < 0.13)
  table3_points: 0.10        # C8: a cell agrees within 10 points, twice the binomial s.e. of a
                             # 100-episode rate near 50 % (5 points), the paper's precision
  above_expert: 0.05         # C4 "not far above its expert": at most 5 % above the demonstrating
                             # expert's return, about 2 s.e. of the experts' selection spread
  comparable_margin: 0.05    # C3 "comparable": normalised final returns within 5 % of the
                             # expert's return, the same tolerance as above_expert
  statistic: iqm             # judged aggregate over seeds: iqm (Agarwal et al. 2021; robust to
                             # one outlying seed) or mean; Table 3 cells always use the mean
  bootstrap:
    resamples: 10000         # percentile bootstrap resamples (CI bounds move < 0.5 % of width)
    seed: 0                  # seeded: the same tables give the same intervals
    confidence: 0.95
  tasks:                     # the study's task in each of the paper's task roles (a 3-D study
    original: original       # maps its own, studies/three_d.yaml); original is training.task,
    continuous: continuous   # and the paper's numbers (C8) apply only where a role is its task
    dense_closure: dense_closure

variants:                    # study variants (README "Study variants"): `snakemake --cores 2
                             # variants` runs the whole study under each; not part of the default run
  - variants/period_0p2s.yaml
  - variants/period_0p8s.yaml
  - variants/current_0p6.yaml
  - variants/sluggish.yaml
  - variants/tight_closure.yaml
  - variants/six_dof.yaml     # the 6-DOF vehicle (`snakemake --cores 2 six_dof`: + its figure)

draws:                       # a second draw of the study (README "A second draw"): `snakemake
                             # --cores 2 draws` runs experts to claims again under other seeds
                             # into results/draws/{k}/ and sets the draws side by side; not part
                             # of the default run
  count: 1                   # draws beside the nominal study (k = 1 .. count)
  seed_step: 100             # draw k: run seeds and expert replicates + k x 100 (seeds 101-110)
  rollout_seed_step: 1000000 # draw k: every rollout seed (selection, demonstrations, evaluation,
                             # delay sweep, robustness, columns, layouts) + k x 10^6

docs:                        # `snakemake --cores 2 docs` (docs/pipeline.md): the runs its
                             # comparisons read, each another finished default run's folder on
                             # the same machine kind (null: the block keeps what it shows)
  before: null               # an earlier commit's run: docs/numerics.md's numerics block
  bf16: null                 # the study with training.matmul: bf16: its matmul block

more_methods: methods/more_methods.yaml  # beyond the paper's methods (docs/methods.md):
                             # `snakemake --cores 2 methods` trains MAPPO and MAGAIL from BC
                             # beside the nominal runs; not part of the default run

three_d_study: studies/three_d.yaml  # the study on the 3-D tasks (docs/three_d.md): `snakemake
                             # --cores 2 three_d` runs the paper's chain with depth as a decision
                             # into results/three_d/; not part of the default run

formations:                  # trained formations (README "Formations"): `snakemake --cores 2
                             # formations` runs the paper's chain again with n followers; not part
                             # of the default run
  - formations/column2.yaml

mechanism:                   # where the paper's 43 % could come from (docs/mechanism.md): `snakemake
                             # --cores 2 mechanism` plays every final policy in the dense closure
                             # under each level; not part of the default run
  reproduces:                # the paper's pattern in the dense closure, a rule fixed on 2026-12-20
    magail_min: 0.90         # before any level ran: MAGAIL-optimal >= 90 %,
    ippo_max: 0.55           # IPPO <= 55 %,
    gap_low_min: 0.30        # and the lower 95 % bound of MAGAIL - IPPO above 30 points
  episodes: 100              # per run and level (the paper's 100 per task)
  seed: 4000                 # rollout seed: the same episodes at every level
  levels:                    # evaluation-only: an overlay of the world or the evaluation each
    nominal: {what: the world as configured, changes: {}}
    greedy:
      what: greedy (arg-max) actions instead of sampled ones
      changes: {evaluation: {greedy: true}}
    openings_2:              # the ring's openings: 2 of 32 slots open per side (gap 8.6 m, not 12.3)
      what: 2 open slots per side (gap 8.6 m)
      changes: {tasks: {dense_closure: {rings: [{centre: [85.0, 0.0], radius: 20.0, slots: 32,
                                                 cylinder_radius: 1.5, open_slots: [0, 1, 16, 17]}]}}}
    openings_1:              # 1 open slot per side (gap 4.8 m: 2.4 m to each cylinder at the middle)
      what: 1 open slot per side (gap 4.8 m)
      changes: {tasks: {dense_closure: {rings: [{centre: [85.0, 0.0], radius: 20.0, slots: 32,
                                                 cylinder_radius: 1.5, open_slots: [0, 16]}]}}}
    time_limit_120s:         # a definition the paper may have used: 120 s instead of our 180 s
      what: time limit 120 s (300 steps) instead of 180 s
      changes: {world: {time_limit_steps: 300}}
    obstacle_min_3m:         # another: an obstacle closer than 3 m fails (ours 2 m)
      what: obstacle failure distance 3 m instead of 2 m
      changes: {termination: {obstacle_min: 3.0}}
    budget_25:               # the training budget: each run's snapshot at 25 % of its episodes
      what: the policies at 25 % of training
      changes: {}
      budget: 0.25
    budget_50:
      what: the policies at 50 % of training
      changes: {}
      budget: 0.5
    budget_75:
      what: the policies at 75 % of training
      changes: {}
      budget: 0.75
  more_seeds:                # hypothesis 1, the draw at the paper's size (results/mechanism/more_seeds/)
    baseline: 30             # IPPO seeds beyond runs.seeds (40 in all)
    imitation_optimal: 20    # MAGAIL-optimal seeds beyond runs.seeds (30 in all: three per expert
                             # replicate, by seed mod 10, so that three-seed studies are drawn)
    studies: 10000           # paper-sized studies drawn: one expert, n seeds per method,
    episodes: 100            # 100 episodes per method (the paper's)
  retrained:                 # a study each (results/mechanism/studies/{name}/): it retrains what
                             # its overlay changes (here the MAGAIL runs) and shares the rest
    reward_negative:         # log D <= 0: every step alive costs (the survival bonus reversed)
      what: "MAGAIL's reward log D (negative) instead of -log(1 - D)"
      changes: {magail: {reward_form: negative}}
    reward_logit:            # log D - log(1 - D): sign-neutral (AIRL's form)
      what: "MAGAIL's reward log D - log(1 - D) (sign-neutral)"
      changes: {magail: {reward_form: logit}}

three_d:                     # depth as a decision (SPEC §14, docs/three_d.md): off by default; needs
  enabled: false             # vehicle.model six_dof. Each action of Tables 1-2 is paired with each
  depth_rates: [-0.3, 0.0, 0.3]  # m/s: rate of the agent's depth set-point (down positive), which
                             # the 6-DOF depth autopilot follows (SPEC §14: why a set-point rate)
  set_point: [2.0, 23.0]     # m, the set-point's limits
  follower_offset: 0.0       # m, follower i's target depth minus its predecessor's (0: the planar
                             # formation's geometry in depth)
  bottom: 25.0               # m, a flat seabed
  surface_min: 0.5           # m: shallower fails (surfaced)
  bottom_min: 1.0            # m: closer to the seabed fails (grounded)
  depth_error_max: 10.0      # m: |e_z| at or above it fails (as g_L >= 30 for the route)
  depth_divisor: 10.0        # m: reward term -|e_z| / depth_divisor (Eq. 15/19's heading-term form)
  depth_scale: 10.0          # m: policies see e_z / depth_scale
  elevations: [-90.0, -45.0, -15.0, 15.0, 45.0, 90.0]  # deg (up positive): the vertical fan, one
                             # ray each in the heading's vertical plane; reads obstacles, surface, seabed
  delay_depth: false         # true: the predecessor's depth reaches the follower with its position
                             # (delayed by world.delay_s, lost with it); false: at once (SPEC §14)
  obstacle_rise: null        # training only: {fraction, episode_steps} grows the task's obstacles
                             # from their base to full height over that part of the episode budget
                             # (SPEC §14; studies/three_d.yaml sets it); null: the task as it stands
  tasks:                     # the 3-D tasks; every planar task is one too, its cylinders surface to seabed
    ridge:                   # a ridge across the area the leader must pass over (route at 12 m,
      route_depth: 12.0      # ridge top at 7 m: about 5 m above the route)
      prisms:
        - {shape: box, centre: [80.0, 0.0], size: [2.0, 40.0], depth: [7.0, 25.0]}
    surface:                 # a surface obstacle (a pontoon's keel) on the route: under or around
      route_depth: 4.0
      prisms:
        - {shape: cylinder, centre: [80.0, 0.0], size: [6.0], depth: [0.0, 9.0]}
    closure_3d:              # the dense closure whose openings are 10-25 m deep: the ring stands
      route_depth: 5.0       # surface to seabed, its open slots closed down to 10 m
      rings:
        - centre: [85.0, 0.0]
          radius: 20.0
          slots: 32
          cylinder_radius: 1.5
          open_slots: [31, 0, 1, 15, 16, 17]
          open_depth: [10.0, 25.0]
