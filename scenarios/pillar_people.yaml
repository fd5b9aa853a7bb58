name: pillar_people
description: >-
  A 10 x 10 m hall with a 1.2 m square pillar in the middle of the wheelchair's line; people
  walk around the pillar on both sides, one stands next to it (social force).
world:
  bounds: [0.0, 0.0, 10.0, 10.0]
  obstacles:
    - [[4.4, 4.4], [5.6, 4.4], [5.6, 5.6], [4.4, 5.6]]
wheelchair:
  start: [1.0, 5.0, 0.0]
  goal: [9.0, 5.0]
pedestrians:
  model: social_force
  list:
    - {position: [5.0, 8.5], velocity: [0.0, -0.8], radius: 0.3, goal: [5.0, 1.5]}
    - {position: [3.0, 2.0], velocity: [0.7, 0.5], radius: 0.3, goal: [7.0, 8.0]}
    - {position: [8.0, 3.0], velocity: [-0.8, 0.3], radius: 0.3, goal: [2.0, 7.0]}
    - {position: [6.5, 6.3], velocity: [0.0, 0.0], radius: 0.3}
    - {position: [7.5, 8.0], velocity: [-0.6, -0.6], radius: 0.3, goal: [2.5, 3.0]}
duration: 60.0
seed: 13
