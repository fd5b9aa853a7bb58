name: pillar_step_out
description: >-
  A hallway with a pillar just beside the wheelchair's line; a person hidden behind it steps
  out and walks across the line at 0.8 m/s, not looking at the chair, about 1.2 m in front of
  a chair driving at 0.6 m/s (the collision monitor's first test).
world:
  bounds: [0.0, 0.0, 12.0, 6.0]
  obstacles:
    - [[1.95, 3.1], [2.55, 3.1], [2.55, 4.9], [1.95, 4.9]]
wheelchair:
  start: [1.0, 2.5, 0.0]
  goal: [11.0, 2.5]
pedestrians:
  model: constant_velocity
  list:
    - {position: [2.9, 4.11], velocity: [0.0, -0.8], radius: 0.3}
duration: 20.0
hold_s: 0.0
seed: 3
