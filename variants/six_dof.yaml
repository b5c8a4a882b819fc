# A six-degree-of-freedom vehicle (Fossen's equations, depth held by an autopilot on the elevators; SPEC §13, docs/vehicle.md): the one simulator assumption no other variant varies, the class of the model.
vehicle:
  model: six_dof
experts:
  seeds: [0]                 # one expert replicate; selection targets as nominal (same steps)
runs:
  seeds: [1, 2, 3, 4, 5]
