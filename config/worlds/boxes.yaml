# A 10 m cube with a few boxes between the usual start (1, 5, 5) and goal (9, 5, 5).
bounds: {min: [0, 0, 0], max: [10, 10, 10]}
resolution_m: 0.1
obstacles:
  # A tall slab across the direct line; the way round is through y < 2 or y > 8, or over it.
  - {type: box, center: [5, 5, 4], size: [1, 6, 8]}
  - {type: box, center: [3, 2, 5], size: [1, 1, 10]}
  - {type: box, center: [7, 8, 5], size: [1.5, 1.5, 10]}
  - {type: box, center: [7, 2.5, 7], size: [2, 2, 2]}
  - {type: sphere, center: [2.5, 7, 3], radius: 1}
