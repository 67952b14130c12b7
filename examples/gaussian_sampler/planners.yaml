# Planner registry pairing the example sampler with two stock planners (and, for comparison,
# the same planners with the stock ellipsoid sampler and with OMPL's default sampler).
#
#   mavplan plan problems/slalom.yaml --planners planners.yaml --planner rrtstar_gaussian --json
#
# plugin_path is relative to this file: the plugin is built into build/plugins/ (see README).
# Stock plugins (planners, the ellipsoid sampler) come from the installed prefix as usual.
plugin_path: [build/plugins]
default_planner: rrtconnect_gaussian

samplers:
  gaussian:
    type: example::GaussianSampler
    description: Gaussian tube (1 m) around the target trajectory, 10 % uniform draws
    params: {stddev_m: 1.0, uniform_probability: 0.1}
  ellipsoid:
    type: mavplan::EllipsoidSampler
    description: the paper's X_reduced around the straight start-goal line
    params: {conjugate_diameter_m: 4.0}

planners:
  rrtstar_gaussian:
    type: ompl::geometric::RRTstar
    sampler: gaussian
  rrtconnect_gaussian:
    type: ompl::geometric::RRTConnect
    sampler: gaussian
  rrtstar_ellipsoid:
    type: ompl::geometric::RRTstar
    sampler: ellipsoid
  rrtconnect_ellipsoid:
    type: ompl::geometric::RRTConnect
    sampler: ellipsoid
  rrtstar:
    type: ompl::geometric::RRTstar
    description: RRT* with OMPL's default (uniform) sampler, the baseline
