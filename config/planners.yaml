# The default planner registry: instances by id, each with a plugin `type`.
#
#   <id>:
#     type:        plugin type (see `mavplan plugins`)                    required
#     sampler:     a sampler id from `samplers:` below; default: the space's own uniform sampler
#     params:      the planner's OMPL parameters (`mavplan plugins` lists them with defaults);
#                  an unknown name or out-of-range value is an error
#     termination: first_solution (default: stop at the first exact solution, the paper's
#                  setting for real-time replanning) | time_limit (keep improving until the limit)
#     smooth:      bspline (default: the paper's B-spline, re-checked; falls back to shortcut,
#                  then to the raw path if it would collide) | shortcut | shortcut_bspline
#                  (string pulling first, then the B-spline: shorter, not the paper's) | none
#     description: free text shown by `mavplan planners`
#
# One type may appear under several ids with different parameters.
# plugin_path: [dir, ...]   # optional extra plugin directories, relative to this file

default_planner: rrtconnect

samplers:
  uniform:
    type: mavplan::UniformSampler
    description: uniform over the world bounds (the baseline sampler)
  ellipsoid:
    type: mavplan::EllipsoidSampler
    description: the paper's X_reduced, a prolate ellipsoid from start to goal (4 m conjugate diameter)
    params: {conjugate_diameter_m: 4.0}

planners:
  improved_rrtstar:
    type: mavplan::TrajectoryAwareRRTstar
    sampler: ellipsoid
    smooth: bspline
    description: the paper's improved RRT* (X_reduced ellipsoid + trajectory-aware samples), first solution
    params: {ball_radius_m: 4.0, points_per_attempt: 10, attempts: 2, fail_safe_distance_m: 0.5}
  improved_rrtconnect:
    type: mavplan::TrajectoryAwareRRTConnect
    sampler: ellipsoid
    smooth: shortcut_bspline
    description: the improved planner, bidirectional (X_reduced ellipsoid + trajectory-aware samples, RRT-Connect trees)
    params: {ball_radius_m: 4.0, points_per_attempt: 10, attempts: 2, fail_safe_distance_m: 0.5}
  astar:
    type: mavplan::AStar
    description: A* on the world's voxel lattice (26-connected, no corner cutting)
  rrtstar_ellipsoid:
    type: ompl::geometric::RRTstar
    sampler: ellipsoid
  rrtconnect_ellipsoid:
    type: ompl::geometric::RRTConnect
    sampler: ellipsoid
  rrtconnect:
    type: ompl::geometric::RRTConnect
  rrt:
    type: ompl::geometric::RRT
  rrtstar:
    type: ompl::geometric::RRTstar
  rrtstar_uniform:
    type: ompl::geometric::RRTstar
    sampler: uniform
    description: RRT* drawing from the uniform sampler plugin (planner + sampler pairing)
  rrtstar_anytime:
    type: ompl::geometric::RRTstar
    termination: time_limit
    description: RRT* refining until the time limit
  informed_rrtstar:
    type: ompl::geometric::InformedRRTstar
  sorrtstar:
    type: ompl::geometric::SORRTstar
  bitstar:
    type: ompl::geometric::BITstar
  prmstar:
    type: ompl::geometric::PRMstar
  lazyprmstar:
    type: ompl::geometric::LazyPRMstar
  fmtstar:
    type: ompl::geometric::FMT
