# A stronger ocean current, 0-0.6 m/s (E7: the paper gives no speeds; we chose at most 0.3 m/s, a fifth of cruise).
current:
  speed_max: 0.6
  initial_speed: [0.0, 0.6]
experts:
  seeds: [0]                 # one expert replicate; selection targets as nominal (same steps)
runs:
  seeds: [1, 2, 3, 4, 5]
