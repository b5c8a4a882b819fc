# CI: a tiny variant with the 6-DOF vehicle in a stronger current (a second module beside the first; physics, so it shares no training).
vehicle:
  model: six_dof
current:
  speed_max: 0.6
  initial_speed: [0.0, 0.6]
experts:
  seeds: [0]
