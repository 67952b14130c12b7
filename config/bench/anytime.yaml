# Cost over time of the anytime planners on the paper's Table 1 worlds: every run uses the full
# 1 s budget and records its best cost at each improvement (plots/anytime_cost_over_time.svg,
# and the OMPL logs' progress table for Planner Arena). Run with:
#   build/bin/mavplan bench config/bench/anytime.yaml --out docs/bench/anytime --jobs 1
name: anytime
kind: planning
planners: [improved_rrtstar, rrtstar_anytime, informed_rrtstar, bitstar]
reference: rrtstar_anytime
worlds: [worlds/table1_boxes_*.yaml]
runs: 10
termination: time_budget   # always the whole budget
time_limit_s: 1.0
memory_limit_mb: 4096
seed: 1
