# Simulator world: a static forest across the path from (0, 0) to (50, 0) along +x.
# Trunks are seeded by the simulator's `seed` parameter: same seed, same forest.
bounds: {min: [-5, -15, 0], max: [55, 15, 12]}
ground: true
forests:
  - area: {min: [4, -12], max: [46, 12]}
    density_per_m2: 0.08          # about 81 trees
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.0                # between trunk surfaces: every gap passes a 0.3 m body
    keep_out:
      - {center: [0, 0], radius_m: 2.5}    # start
      - {center: [50, 0], radius_m: 2.5}   # goal
