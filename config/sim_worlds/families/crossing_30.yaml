# Scenario family crossing_30: a mover crossing the route at 30° (nearly along it). Written by tools/families.py; seeded by the flight.
bounds: {min: [-5, -15, 0], max: [55, 15, 12]}
ground: true
forests:
  - area: {min: [4, -12], max: [46, 12]}
    density_per_m2: 0.05
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.2
    keep_out: [{center: [0, 0], radius_m: 2.5}, {center: [50, 0], radius_m: 2.5}]
encounters:
  - {family: crossing, angle_deg: [25, 35], route: {from: [0, 0, 2], to: [50, 0, 2]}, shape: {type: sphere, radius: 0.4}}
