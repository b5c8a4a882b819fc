# The study on the 3-D tasks (SPEC §14, docs/three_d.md): the paper's chain with depth as a decision, trained on the ridge (the 3-D task's "original") and evaluated on it, the surface obstacle and the dense closure in 3-D (its "continuous" and "dense closure", unseen in training).
vehicle:
  model: six_dof
three_d:
  enabled: true
  obstacle_rise: {fraction: 0.5, episode_steps: 250}  # training only: the ridge grows from the
                             # seabed over the first half of the budget (SPEC §14, its second run)
training:
  task: ridge
evaluation:
  tasks: [ridge, surface, closure_3d]
claims:
  tasks: {original: ridge, continuous: surface, dense_closure: closure_3d}
