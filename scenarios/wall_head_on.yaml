name: wall_head_on
description: >-
  A short hallway ending in a wall 4 m ahead of the wheelchair, no one else: with a faulty
  controller commanding 0.6 m/s straight on, only the collision monitor stops the chair.
world:
  bounds: [0.0, 0.0, 6.0, 4.0]
wheelchair:
  start: [1.0, 2.0, 0.0]
  goal: [1.0, 3.5]
pedestrians:
  model: constant_velocity
  list: []
duration: 16.0
hold_s: 0.0
seed: 1
