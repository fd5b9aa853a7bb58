name: goal_by_the_wall
description: >-
  A goal 0.48 m from the hallway's east wall (the chair's radius is 0.45 m, so it fits),
  reached past one person walking across the line. On the planner's occupancy grid the
  rasterised wall blocks the goal by a few centimetres; the planner moves it to the nearest
  point the chair fits (goal_tolerance) instead of refusing it.
world:
  bounds: [0.0, 0.0, 10.0, 5.0]
wheelchair:
  start: [1.0, 2.5, 0.0]
  goal: [9.52, 2.5]
pedestrians:
  model: constant_velocity
  list:
    - {position: [5.0, 0.8], velocity: [0.0, 0.3], radius: 0.3}
duration: 60.0
seed: 1
