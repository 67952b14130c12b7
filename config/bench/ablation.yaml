# Which of the paper's two modifications does what: the ellipsoid sampler alone (with RRT* and
# RRTConnect), and with the trajectory-aware refinement (improved_rrtstar), on both world sets.
#   build/bin/mavplan bench config/bench/ablation.yaml --out docs/bench/ablation
name: ablation
kind: planning
planners: [improved_rrtstar, rrtstar_ellipsoid, rrtstar, rrtconnect_ellipsoid, rrtconnect]
reference: rrtstar
problems: [worlds/table1_boxes_*.yaml, worlds/forest_*.yaml]
runs: 50
time_limit_s: 1.0
seed: 1
