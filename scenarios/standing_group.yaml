name: standing_group
description: >-
  A 12 x 6 m hallway; a group of four people stands chatting right on the straight line from
  start to goal (social force, no goal, zero velocity: they stay unless pushed, and step
  aside when the wheelchair comes close). The wheelchair must go around the group.
world:
  bounds: [0.0, 0.0, 12.0, 6.0]
wheelchair:
  start: [1.0, 3.0, 0.0]
  goal: [11.0, 3.0]
pedestrians:
  model: social_force
  list:
    - {position: [6.0, 2.6], velocity: [0.0, 0.0], radius: 0.3}
    - {position: [6.0, 3.4], velocity: [0.0, 0.0], radius: 0.3}
    - {position: [5.4, 3.0], velocity: [0.0, 0.0], radius: 0.3}
    - {position: [6.6, 3.0], velocity: [0.0, 0.0], radius: 0.3}
duration: 60.0
seed: 12
