name: dense_crowd
description: >-
  A dense crowd of 18 social-force pedestrians in a 12 x 12 m hall, each walking to the
  opposite side (goals mirrored through the centre), so every path crosses the middle of the
  wheelchair's line.
world:
  bounds: [0.0, 0.0, 12.0, 12.0]
wheelchair:
  start: [1.0, 6.0, 0.0]
  goal: [11.0, 6.0]
pedestrians:
  model: social_force
  list:
    - {position: [3.19, 2.21], velocity: [0.348, 0.489], radius: 0.3, goal: [8.33, 9.43]}
    - {position: [3.09, 5.79], velocity: [0.926, 0.09], radius: 0.3, goal: [9.35, 6.4]}
    - {position: [3.19, 9.21], velocity: [0.663, -0.788], radius: 0.3, goal: [8.6, 2.78]}
    - {position: [4.35, 2.61], velocity: [0.219, 0.483], radius: 0.3, goal: [7.25, 9.01]}
    - {position: [4.34, 6.3], velocity: [0.827, -0.065], radius: 0.3, goal: [7.63, 6.04]}
    - {position: [4.1, 9.4], velocity: [0.292, -0.536], radius: 0.3, goal: [7.8, 2.6]}
    - {position: [5.48, 2.37], velocity: [0.131, 0.626], radius: 0.3, goal: [6.97, 9.48]}
    - {position: [5.31, 5.84], velocity: [0.608, 0.327], radius: 0.3, goal: [6.5, 6.48]}
    - {position: [5.54, 9.72], velocity: [0.13, -0.749], radius: 0.3, goal: [6.86, 2.12]}
    - {position: [6.72, 2.33], velocity: [-0.23, 0.953], radius: 0.3, goal: [4.85, 10.08]}
    - {position: [6.77, 6.01], velocity: [-0.775, -0.198], radius: 0.3, goal: [5.2, 5.61]}
    - {position: [6.49, 9.47], velocity: [-0.174, -1.046], radius: 0.3, goal: [5.39, 2.87]}
    - {position: [7.77, 2.25], velocity: [-0.214, 0.474], radius: 0.3, goal: [4.47, 9.54]}
    - {position: [7.83, 5.92], velocity: [-0.59, 0.108], radius: 0.3, goal: [4.56, 6.52]}
    - {position: [7.83, 9.76], velocity: [-0.476, -0.981], radius: 0.3, goal: [4.17, 2.22]}
    - {position: [9.06, 2.44], velocity: [-0.709, 0.72], radius: 0.3, goal: [2.48, 9.12]}
    - {position: [9.15, 6.3], velocity: [-0.965, -0.099], radius: 0.3, goal: [2.92, 5.66]}
    - {position: [9.0, 9.77], velocity: [-0.407, -0.507], radius: 0.3, goal: [3.09, 2.42]}
duration: 90.0
seed: 15
