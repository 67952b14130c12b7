# Ten seeded random forests (10 x 10 x 5 m, vertical trunks, robot sphere 0.3 m). Run with:
#   build/bin/mavplan bench config/bench/forest.yaml --out docs/bench/forest --jobs 1
name: forest
kind: planning
planners: [improved_rrtstar, rrtstar, informed_rrtstar, bitstar, rrtconnect, astar]
reference: astar
worlds: [worlds/forest_*.yaml]
runs: 50
termination: first_solution   # stop at the first exact solution (the paper's setting)
time_limit_s: 1.0             # ... or at this cap
memory_limit_mb: 4096         # per run's process (RLIMIT_AS); a run over it is recorded as failed
seed: 1
