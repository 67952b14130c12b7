# Box robot (1.0 x 1.0 x 0.8 m) in 20 OctoMap forests (10 x 10 x 5 m, 0.1 m voxels), the voxel
# grid collider (the default). Regenerate the worlds with tools/voxel_worlds.sh; run with:
#   build/bin/mavplan bench config/bench/voxel.yaml --out docs/bench/voxel/grid --jobs 1
# Compared with voxel_fcl.yaml (the same voxels checked by FCL) and with the textbook OMPL setup
# (build/bin/mavplan_textbook_ompl); see docs/bench/voxel/README.md.
name: voxel
kind: planning
planners: [improved_rrtstar, improved_rrtconnect, rrtstar, bitstar, rrtconnect, astar]
reference: astar
worlds: [worlds/voxel/forest_box_*.yaml]
runs: 10
termination: first_solution
time_limit_s: 1.0
memory_limit_mb: 4096
seed: 1
