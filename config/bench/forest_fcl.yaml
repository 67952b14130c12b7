# config/bench/forest_grid.yaml's problems as primitives (config/bench/forest.yaml's worlds), checked
# by FCL, with the same planners and runs: the comparison of docs/bench/voxel/sphere/
# (tools/sphere_bench.sh). forest.yaml stays the paper's setting (50 runs, its planner list).
name: forest_fcl
kind: planning
planners: [improved_rrtstar, improved_rrtconnect, rrtstar, bitstar, rrtconnect, astar]
reference: astar
worlds: [worlds/forest_*.yaml]
runs: 10
termination: first_solution
time_limit_s: 1.0
memory_limit_mb: 4096
seed: 1
