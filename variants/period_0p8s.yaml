# Control period 0.8 s (E10: the paper gives none; we chose 0.4 s): the policies act half as often, the time limit stays 180 s.
sim:
  control_period_s: 0.8
world:
  time_limit_steps: 225      # 180 s, as nominal; world.delay_s and the delay sweep are in seconds already
experts:
  seeds: [0]                 # one expert replicate (the nominal study has ten)
  # returns are sums over control steps: half the steps in the same 180 s, so the selection
  # targets are the nominal ones x 0.4 / 0.8 (the rule, not a tuned number)
  targets:
    optimal: [100.0, 100.0]
    suboptimal: [90.0, 75.0]
runs:
  seeds: [1, 2, 3, 4, 5]
