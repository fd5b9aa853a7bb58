name: thesis_sim1
description: >-
  Thesis section 6.3.1-6.3.2 (Simulation 1): pedestrians and wheelchair moving in the same
  direction along a 10 x 5 m hallway; the wheelchair overtakes three slower pedestrians.
  The thesis runs it with epsilon_max = 1.0 m and 0.5 m.
world:
  bounds: [0.0, 0.0, 10.0, 5.0]
wheelchair:
  start: [0.5, 2.0, 0.0]
  goal: [7.0, 2.0]
pedestrians:
  model: constant_velocity
  list:
    - {position: [3.0, 1.5], velocity: [0.1, 0.0], radius: 0.3}
    - {position: [3.0, 2.5], velocity: [0.1, 0.0], radius: 0.3}
    - {position: [3.0, 3.5], velocity: [0.4, 0.0], radius: 0.3}
parameters:
  mpc_controller: {epsilon_max: 1.0}
duration: 60.0
seed: 1
