# Ten seeded random forests (10 x 10 x 5 m, vertical trunks, robot sphere 0.3 m). Run with:
#   build/bin/mavplan bench config/bench/forest.yaml --out docs/bench/forest
name: forest
kind: planning
planners: [improved_rrtstar, rrtstar, informed_rrtstar, bitstar, rrtconnect, astar]
reference: astar
problems: [worlds/forest_*.yaml]
runs: 50
time_limit_s: 1.0
seed: 1
