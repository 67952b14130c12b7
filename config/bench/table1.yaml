# The paper's Table 1 setting: ten seeded 10 m cubes at 0.1 m resolution with 60 random boxes
# under 1 m, start near (0, 0, 0), goal near (8.9, 9.9, 9.9). Run with:
#   build/bin/mavplan bench config/bench/table1.yaml --out docs/bench/table1 --jobs 1
name: table1
kind: planning
planners: [improved_rrtstar, rrtstar, informed_rrtstar, bitstar, rrtconnect, astar]
reference: astar          # length ratios against A*'s (optimal on the 0.1 m lattice)
worlds: [worlds/table1_boxes_*.yaml]
runs: 50
termination: first_solution   # stop at the first exact solution (the paper's setting)
time_limit_s: 1.0             # ... or at this cap
memory_limit_mb: 4096         # per run's process (RLIMIT_AS); a run over it is recorded as failed
seed: 1
