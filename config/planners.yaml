# The default planner registry: instances by id, each with a plugin `type`.
#
#   <id>:
#     type:        plugin type (see `mavplan plugins`)                    required
#     sampler:     a sampler id from `samplers:` below; default: the space's own uniform sampler
#     params:      the planner's OMPL parameters (`mavplan plugins` lists them with defaults);
#                  an unknown name or out-of-range value is an error
#     termination: first_solution (default: stop at the first exact solution, the paper's
#                  setting for real-time replanning) | time_limit (keep improving until the limit)
#     description: free text shown by `mavplan planners`
#
# One type may appear under several ids with different parameters.
# plugin_path: [dir, ...]   # optional extra plugin directories, relative to this file

default_planner: rrtconnect

samplers:
  uniform:
    type: mavplan::UniformSampler
    description: uniform over the world bounds (the baseline sampler)

planners:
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
