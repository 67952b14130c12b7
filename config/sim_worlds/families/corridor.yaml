# Scenario family corridor: a 3 m corridor between walls, shared with a mover coming down it. Written by tools/families.py; seeded by the flight.
bounds: {min: [-5, -15, 0], max: [55, 15, 12]}
ground: true
forests:
  - area: {min: [4, -12], max: [46, 12]}
    density_per_m2: 0.05
    trunk_radius_m: [0.1, 0.3]
    height_m: [4, 9]
    min_gap_m: 1.2
    keep_out: [{center: [0, 0], radius_m: 2.5}, {center: [50, 0], radius_m: 2.5}, {center: [20, 0], radius_m: 3}, {center: [27, 0], radius_m: 3}, {center: [34, 0], radius_m: 3}]
obstacles:
  - {type: box, center: [27, 1.75, 3], size: [20, 0.5, 6]}
  - {type: box, center: [27, -1.75, 3], size: [20, 0.5, 6]}
encounters:
  - {family: head_on, at_m: [25, 30], lateral_m: [-0.4, 0.4], speed_mps: [0.6, 1.2], span_m: 40, route: {from: [0, 0, 2], to: [50, 0, 2]}, shape: {type: sphere, radius: 0.4}}
