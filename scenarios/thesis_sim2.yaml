name: thesis_sim2
description: >-
  Thesis section 6.3.3-6.3.4 (Simulation 2): pedestrians and wheelchair moving in opposite
  directions in a 10 x 10 m room; two slow pedestrians cross below, two come head-on.
  The thesis runs it with epsilon_max = 1.0 m and 0.5 m.
world:
  bounds: [0.0, 0.0, 10.0, 10.0]
wheelchair:
  start: [0.5, 6.0, 0.0]
  goal: [8.5, 6.0]
pedestrians:
  model: constant_velocity
  list:
    - {position: [2.0, 2.5], velocity: [0.1, 0.0], radius: 0.3}
    - {position: [2.0, 3.5], velocity: [0.1, 0.0], radius: 0.3}
    - {position: [7.5, 5.5], velocity: [-0.2, 0.0], radius: 0.3}
    - {position: [7.5, 6.5], velocity: [-0.2, 0.0], radius: 0.3}
parameters:
  mpc_controller: {epsilon_max: 1.0}
duration: 60.0
seed: 2
