# Simulator world: a forest like forest.yaml plus moving obstacles that cross the path from
# (0, 0) to (50, 0) along +x at 2 m altitude. The forest is three patches with clear lanes at
# x = 15 and x = 30 and a clearing round the circling pole, so no mover ever passes through a
# trunk (tests/test_sim_world.cpp checks this).
bounds: {min: [-5, -15, 0], max: [55, 15, 12]}
ground: true
forests:
  - area: {min: [4, -12], max: [13.5, 12]}
    density_per_m2: 0.08
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.0
    keep_out: [{center: [0, 0], radius_m: 2.5}]       # start
  - area: {min: [16.5, -12], max: [28.5, 12]}
    density_per_m2: 0.08
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.0
  - area: {min: [31.5, -12], max: [46, 12]}
    density_per_m2: 0.08
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.0
    keep_out:
      - {center: [50, 0], radius_m: 2.5}              # goal
      - {center: [42, 0], radius_m: 3.2}              # the pole's circle (2.5 m + its 0.3 m + margin)
moving_obstacles:
  # A ball crossing the path at x = 15, back and forth between y = -7 and y = 7.
  - shape: {type: sphere, radius: 0.5}
    motion: {pattern: line, from: [15, -7, 2], to: [15, 7, 2], speed_mps: 1.0}
  # A crate crossing the other way at x = 30, faster.
  - shape: {type: box, size: [0.8, 0.8, 0.8]}
    motion: {pattern: line, from: [30, 7, 2], to: [30, -7, 2], speed_mps: 1.5}
  # A pole circling across the path near the goal (centre on the path).
  - shape: {type: cylinder, radius: 0.3, height: 4}
    motion: {pattern: circle, center: [42, 0, 2], radius_m: 2.5, speed_mps: 0.8}
