# The scheduler's overhead (docs/cluster.md): 200 planning runs, run once with
#   build/bin/mavplan bench config/bench/cluster_overhead.yaml --jobs 2 --out runs/overhead_local
# and once on Slurm, 2 tasks of 1 core each:
#   build/bin/mavplan bench config/bench/cluster_overhead.yaml --slurm 2 --out runs/overhead_slurm
name: cluster_overhead
kind: planning
planners: [improved_rrtstar, rrtconnect]
reference: rrtconnect
worlds: [worlds/forest_*.yaml]   # 10 forests
runs: 10                          # 10 worlds x 2 planners x 10 runs = 200 runs
termination: first_solution
time_limit_s: 1.0
seed: 1
