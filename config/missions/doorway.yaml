# A blocked doorway (config/sim_worlds/doorway.yaml): a cart patrols in front of the only door;
# the vehicle waits for it to pass (motion.space_time) instead of hovering and retrying.
name: doorway
drone:
  type: mavplan::SimDrone
  params: {world_file: ../sim_worlds/doorway.yaml, real_time_factor: 1.0, seed: 0}
map: {type: mavplan::RTreeMap, params: {resolution_m: 0.2}}
perception: ../perception.yaml
planner: improved_rrtstar
robot: {radius_m: 0.3}
estimator:
  split_distance_m: 1.0         # Eq. 1: longest segment of the split waypoints
  replanning_distance_m: 10.0   # T_online window length along the path
  delta_m: 0.6                  # pop P_next when closer than this
  obs_avoid_distance_m: 5.0     # avoid zone checked on T_online each cycle (paper: 5 m)
  spline_step_m: 0.5            # T_target sampling step
  safety_margin_m: 0.3          # added to the body for conflict checks and replans
controller:
  max_speed_mps: 1.5
  max_accel_mps2: 2.0
  max_yaw_rate_rps: 1.0
  command_rate_hz: 15.0         # the paper's rate
executive:
  keep_flying_while_replanning: false   # the paper: zero velocity while a replan is in flight
  fail_safe_distance_m: 0.2           # below safety_margin_m: mapped obstacle this close: stop, back away
  escape_speed_mps: 1.5
  planner_time_limit_s: 0.25
  primary_time_limit_s: 0.01            # improved RRT* solves in ~0.3 ms (p50); past 10 ms RRT-Connect takes over
timeouts: {mission_s: 120, odometry_s: 0.5, clouds_s: 1.5, planner_s: 2.0}
waypoints: [[0, 0, 2], [20, 0, 2]]
# Waiting is preferred here: the only way on is the door, so a "way round" the cart's prediction
# is a race along the wall that comes back (forest_moving keeps the default 2 s, where detours
# exist: docs/space_time.md).
motion: {enabled: true, space_time: first, space_time_max_delay_s: 30}
