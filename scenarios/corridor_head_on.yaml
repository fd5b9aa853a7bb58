name: corridor_head_on
description: >-
  A 14 x 3 m corridor; one pedestrian walks head-on toward the wheelchair along its straight
  line at 0.6 m/s without reacting (constant velocity). The corridor leaves 3.0 - 0.9 - 0.6 =
  1.5 m to pass each other.
world:
  bounds: [0.0, 0.0, 14.0, 3.0]
wheelchair:
  start: [1.0, 1.5, 0.0]
  goal: [13.0, 1.5]
pedestrians:
  model: constant_velocity
  list:
    - {position: [12.5, 1.5], velocity: [-0.6, 0.0], radius: 0.3}
duration: 60.0
seed: 11
