# Simulator world: a 320 m long corridor of forest along +x, for the long-range mission from
# (0, 0) to (320, 0) at 2 m altitude, with two movers crossing the path: a ball on a line at
# x = 100 (a clear lane splits the forest there) and a ball looping a diamond in a clearing
# round (200, 0).
bounds: {min: [-10, -20, 0], max: [330, 20, 12]}
ground: true
forests:
  - area: {min: [5, -14], max: [98.5, 14]}
    density_per_m2: 0.05          # about 131 trees
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 10]
    min_gap_m: 1.2
    keep_out: [{center: [0, 0], radius_m: 2.5}]    # start
  - area: {min: [101.5, -14], max: [315, 14]}
    density_per_m2: 0.05          # about 299 trees
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 10]
    min_gap_m: 1.2
    keep_out:
      - {center: [200, 0], radius_m: 7.0}          # the diamond loop (6 m + the ball + margin)
      - {center: [320, 0], radius_m: 2.5}          # goal
moving_obstacles:
  - shape: {type: sphere, radius: 0.5}
    motion: {pattern: line, from: [100, -10, 2], to: [100, 10, 2], speed_mps: 1.0}
  - shape: {type: sphere, radius: 0.5}
    motion: {pattern: waypoints, points: [[200, -6, 2], [206, 0, 2], [200, 6, 2], [194, 0, 2]], speed_mps: 1.2}
