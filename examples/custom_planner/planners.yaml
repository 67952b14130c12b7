# Planner registry with the example planner beside stock ones.
#
#   mavplan plan problems/window.yaml --planners planners.yaml --planner greedy_rrt --json
#
# plugin_path is relative to this file: the plugin is built into build/plugins/ (see README).
plugin_path: [build/plugins]
default_planner: greedy_rrt

samplers:
  ellipsoid:
    type: mavplan::EllipsoidSampler
    params: {conjugate_diameter_m: 4.0}

planners:
  greedy_rrt:
    type: example::GreedyRRT
    params: {range: 1.0}
  greedy_rrt_ellipsoid:
    type: example::GreedyRRT
    sampler: ellipsoid
    params: {range: 1.0, connect_range: 5.0}
  rrt:
    type: ompl::geometric::RRT
    params: {range: 1.0}
  rrtconnect:
    type: ompl::geometric::RRTConnect
