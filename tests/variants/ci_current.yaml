# CI: a tiny variant with a stronger current (a second module beside the first).
current:
  speed_max: 0.6
  initial_speed: [0.0, 0.6]
experts:
  seeds: [0]
