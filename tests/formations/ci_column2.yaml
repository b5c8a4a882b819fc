# CI: a tiny two-follower chain (experts, demonstrations, MAGAIL, IPPO, BC) through the formation module path.
formation:
  followers: 2
experts:
  seeds: [0]
columns:
  followers: [2]
methods:                     # CI's tiny untrained experts never bring follower 2 near an obstacle,
  magail_optimal: {sampling: uniform}     # so balanced sampling has no obstacle pairs to draw
  magail_suboptimal: {sampling: uniform}  # (tests/test_formation_learners.py tests balanced)
