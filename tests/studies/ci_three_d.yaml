# The CI config's study on the 3-D tasks: studies/three_d.yaml at the CI's tiny size, its ridge moved to x = 55 so that the tiny experts' demonstrations reach it (balanced sampling needs pairs that sense an obstacle).
vehicle:
  model: six_dof
three_d:
  enabled: true
  obstacle_rise: {fraction: 0.5, episode_steps: 250}
  tasks:
    ridge:
      prisms:
        - {shape: box, centre: [55.0, 0.0], size: [2.0, 40.0], depth: [7.0, 25.0]}
training:
  task: ridge
evaluation:
  tasks: [ridge, surface, closure_3d]
claims:
  tasks: {original: ridge, continuous: surface, dense_closure: closure_3d}
