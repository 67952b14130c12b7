# The ten forests (config/bench/forest.yaml's worlds, the same seeds) rasterised into 0.1 m
# OctoMaps, a 0.3 m sphere robot, checked by the voxel grid collider (the default). Regenerate
# the worlds with tools/sphere_grid_worlds.sh; tools/sphere_bench.sh runs this beside forest.yaml
# (FCL on the primitives) and the textbook OMPL setup: docs/bench/voxel/sphere/.
name: forest_grid
kind: planning
planners: [improved_rrtstar, improved_rrtconnect, rrtstar, bitstar, rrtconnect, astar]
reference: astar
worlds: [worlds/sphere_grid/forest_*.yaml]
runs: 10
termination: first_solution
time_limit_s: 1.0
memory_limit_mb: 4096
seed: 1
