# Box robot (1.0 x 1.0 x 0.8 m) in the 20 OctoMap forests of voxel.yaml, the same voxels checked
# by FCL (voxel_collision: fcl, the previous backend). Regenerate the worlds with tools/voxel_worlds.sh; run with:
#   build/bin/mavplan bench config/bench/voxel_fcl.yaml --out docs/bench/voxel/fcl --jobs 1
# Compared with voxel.yaml (the grid collider) and the textbook OMPL setup; docs/bench/voxel/README.md.
name: voxel_fcl
kind: planning
planners: [improved_rrtstar, improved_rrtconnect, rrtstar, bitstar, rrtconnect, astar]
reference: astar
worlds: [worlds/voxel/fcl/forest_box_*.yaml]
runs: 10
termination: first_solution
time_limit_s: 1.0
memory_limit_mb: 4096
seed: 1
