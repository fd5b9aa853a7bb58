name: bad
description: an invalid scenario
world:
  bounds: [0.0, 0.0, 10.0, 5.0]
  obstacles:
    - [[4.0, 2.0], [5.0, 2.0], [5.0, 3.0], [4.0, 3.0]]
wheelchair:
  start: [0.5, 2.0, 0.0]]
  goal: [7.0, 2.0]
pedestrians:
  model: constant_velocity
  list:
    - {position: [3.0, 1.5], velocity: [0.1, 0.0], radius: 0.3}
    - position: [3.0, 3.5]
      velocity: [0.4, 0.0]
      radius: 0.3
duration: 60.0
seed: 1
