# How planning time grows with world size and obstacle density on voxel forests with the box
# robot (1.0 x 1.0 x 0.8 m, 0.1 m OctoMaps, the grid collider). Worlds and run: tools/voxel_scaling.sh
#   build/bin/mavplan bench config/bench/voxel_scaling.yaml --out docs/bench/voxel/scaling --jobs 1
name: voxel_scaling
kind: planning
planners: [improved_rrtstar, improved_rrtconnect, rrtconnect, astar]
reference: astar
worlds: [worlds/voxel_scaling/*.yaml]
runs: 5
termination: first_solution
time_limit_s: 1.0
memory_limit_mb: 4096
seed: 1
