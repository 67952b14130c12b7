# A blocked doorway: a wall across the route at x = 10 with one 3 m door (|y| < 1.5), and a
# slow, wide mover (a cart: a 1 m sphere at 0.6 m/s) patrolling in front of it along the
# wall, at the door when the vehicle arrives. Every spatial way round the mover's prediction
# must cross its line and go through the door: while the cart is in front of the door there is
# none, and the vehicle has to wait for it to pass (space-time replanning, docs/space_time.md).
# Mission: config/missions/doorway.yaml; test: Fly.ABlockedDoorwayIsPassedByWaitingNotHovering.
bounds: {min: [-5, -15, 0], max: [25, 15, 8]}
ground: true
obstacles:
  - {type: box, center: [10, 7.5, 3], size: [0.4, 12, 6]}    # y from 1.5 to 13.5
  - {type: box, center: [10, -7.5, 3], size: [0.4, 12, 6]}   # y from -13.5 to -1.5
moving_obstacles:
  - shape: {type: sphere, radius: 1.0}
    motion: {pattern: line, from: [8, -8, 2], to: [8, 8, 2], speed_mps: 0.6, time_offset_s: 5}
