name: bad
description: an invalid scenario
world:
  bounds: [0.0, 0.0, 10.0, 5.0]
wheelchair:
  start: [0.5, 2.0, 0.0]
  goal: [7.0, 2.0]
duration: 60.0
hold_s: -5.0
seed: 1
