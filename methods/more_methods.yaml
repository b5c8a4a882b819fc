# Beyond the paper's methods (docs/methods.md): MAPPO, the MARL baseline most papers compare against, and MAGAIL started from behaviour cloning, the imitation maintainers' advice when GAIL trails BC; the paper's methods' runs are the nominal study's, read in place.
methods:
  mappo: {kind: mappo, ppo: paper}  # IPPO with centralised critics: each sees every agent's observation
  magail_bc_init: {kind: magail, demos: optimal, sampling: balanced, ppo: paper, init: bc}  # MAGAIL-optimal, actors from BC of the same seed
