# A more sluggish vehicle: rudder lift slope x 0.7 (3.0 -> 2.1 1/rad), a larger turning radius (docs/dynamics.md gives 3.0-3.12).
vehicle:
  rudder:
    lift_slope: 2.1
experts:
  seeds: [0]                 # one expert replicate; selection targets as nominal (same steps)
runs:
  seeds: [1, 2, 3, 4, 5]
