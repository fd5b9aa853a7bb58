name: crossing_flows
description: >-
  Two crossing flows in a 12 x 12 m hall (social force): five people walk north across the
  middle of the wheelchair's line, five walk west toward it, partly along it. People react
  to each other and to the wheelchair.
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
wheelchair:
  start: [1.0, 6.0, 0.0]
  goal: [11.0, 6.0]
pedestrians:
  model: social_force
  list:
    - {position: [5.0, 1.0], velocity: [0.0, 0.9], radius: 0.3, goal: [5.0, 11.0]}
    - {position: [6.0, 0.8], velocity: [0.0, 0.9], radius: 0.3, goal: [6.0, 11.0]}
    - {position: [7.0, 1.2], velocity: [0.0, 0.9], radius: 0.3, goal: [7.0, 11.0]}
    - {position: [5.5, 2.2], velocity: [0.0, 0.9], radius: 0.3, goal: [5.5, 11.0]}
    - {position: [6.5, 2.0], velocity: [0.0, 0.9], radius: 0.3, goal: [6.5, 11.0]}
    - {position: [11.0, 4.0], velocity: [-0.8, 0.0], radius: 0.3, goal: [1.0, 4.0]}
    - {position: [11.2, 5.0], velocity: [-0.8, 0.0], radius: 0.3, goal: [1.0, 5.0]}
    - {position: [10.4, 4.5], velocity: [-0.8, 0.0], radius: 0.3, goal: [1.0, 4.5]}
    - {position: [11.0, 7.5], velocity: [-0.8, 0.0], radius: 0.3, goal: [1.0, 7.5]}
    - {position: [10.3, 8.0], velocity: [-0.8, 0.0], radius: 0.3, goal: [1.0, 8.0]}
duration: 60.0
seed: 14
