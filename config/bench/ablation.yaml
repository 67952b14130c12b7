# Which of the paper's two modifications does what: the ellipsoid sampler alone (with RRT* and
# RRTConnect), and with the trajectory-aware refinement (improved_rrtstar), on both world sets.
#   build/bin/mavplan bench config/bench/ablation.yaml --out docs/bench/ablation --jobs 1
name: ablation
kind: planning
planners: [improved_rrtstar, rrtstar_ellipsoid, rrtstar, rrtconnect_ellipsoid, rrtconnect]
reference: rrtstar
worlds: [worlds/table1_boxes_*.yaml, worlds/forest_*.yaml]
runs: 50
termination: first_solution   # stop at the first exact solution (the paper's setting)
time_limit_s: 1.0             # ... or at this cap
memory_limit_mb: 4096         # per run's process (RLIMIT_AS); a run over it is recorded as failed
seed: 1
