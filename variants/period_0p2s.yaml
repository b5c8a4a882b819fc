# Control period 0.2 s (E10: the paper gives none; we chose 0.4 s): the policies act twice as often, the time limit stays 180 s.
sim:
  control_period_s: 0.2
world:
  time_limit_steps: 900      # 180 s, as nominal; world.delay_s and the delay sweep are in seconds already
experts:
  seeds: [0]                 # one expert replicate (the nominal study has ten)
  # returns are sums over control steps: twice the steps in the same 180 s, so the selection
  # targets are the nominal ones x 0.4 / 0.2 (the rule, not a tuned number)
  targets:
    optimal: [400.0, 400.0]
    suboptimal: [360.0, 300.0]
runs:
  seeds: [1, 2, 3, 4, 5]
