# CI: a tiny variant with another control period (the module path, a config overlay reaching the jobs).
sim:
  control_period_s: 0.8
world:
  time_limit_steps: 225
experts:
  seeds: [0]
