# The same planners on every kind of world the bench reads: a primitive problem file, generated
# worlds (by seed, no files needed), an OctoMap (.bt) and a point cloud (.pcd) with their own
# queries. Two experiments: first solution (1 s cap) and a 0.5 s budget. Run with:
#   build/bin/mavplan bench config/bench/maps.yaml --out runs/maps --jobs 1
name: maps
kind: planning
seed: 1
memory_limit_mb: 4096
worlds:
  - ../problems/boxes.yaml
  - {generate: forest, seeds: {first: 100, count: 2}}
  - name: wall_gap
    world: {bounds: {min: [0, 0, 0], max: [10, 10, 10]}, resolution_m: 0.2, octomap: ../worlds/wall_gap.bt}
    robot: {shape: sphere, radius_m: 0.3}
    queries: [{start: [2, 5, 5], goal: [8, 5, 5]}, {start: [2, 2, 2], goal: [8, 8, 8]}]
  - name: pillars
    world:
      bounds: {min: [0, 0, 0], max: [10, 10, 10]}
      resolution_m: 0.25
      point_cloud: {file: ../worlds/pillars.pcd, resolution_m: 0.25}
    robot: {shape: sphere, radius_m: 0.3}
    queries: [{start: [1, 5, 3], goal: [9, 5, 3]}]
experiments:
  - name: maps_first
    planners: [improved_rrtstar, rrtstar, rrtconnect, astar]
    reference: astar
    runs: 10
    termination: first_solution
    time_limit_s: 1.0
  - name: maps_budget
    planners: [improved_rrtstar, rrtstar_anytime, bitstar]
    reference: rrtstar_anytime
    runs: 5
    termination: time_budget
    time_limit_s: 0.5
