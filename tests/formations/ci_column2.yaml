# CI: a tiny two-follower chain (experts, demonstrations, MAGAIL, IPPO, BC) through the formation module path.
formation:
  followers: 2
experts:
  seeds: [0]
columns:
  followers: [2]
