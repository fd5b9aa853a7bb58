name: thesis_sim3
description: >-
  Thesis section 6.3.5-6.3.6 (Simulation 3): motion in a crowded 10 x 10 m room, six
  pedestrians crossing the wheelchair's line from every side. The thesis reports two replans
  with epsilon_max = 1.0 m and one with epsilon_max = 2.0 m.
world:
  bounds: [0.0, 0.0, 10.0, 10.0]
wheelchair:
  start: [0.5, 5.0, 0.0]
  goal: [9.0, 5.0]
pedestrians:
  model: constant_velocity
  list:
    - {position: [2.5, 7.5], velocity: [0.1, 0.0], radius: 0.3}
    - {position: [3.0, 7.0], velocity: [0.0, -0.2], radius: 0.3}
    - {position: [4.5, 9.0], velocity: [0.0, -0.15], radius: 0.3}
    - {position: [7.5, 6.0], velocity: [-0.15, 0.0], radius: 0.3}
    - {position: [8.0, 4.5], velocity: [-0.15, 0.0], radius: 0.3}
    - {position: [6.0, 2.0], velocity: [0.0, 0.2], radius: 0.3}
parameters:
  mpc_controller: {epsilon_max: 1.0}
duration: 60.0
seed: 3
