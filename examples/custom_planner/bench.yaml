# The example planner against stock RRT and RRTConnect:
#   mavplan bench bench.yaml --out results
name: greedy_rrt
kind: planning
planners_file: planners.yaml
planners: [greedy_rrt, greedy_rrt_ellipsoid, rrt, rrtconnect]
reference: rrt
problems: [problems/window.yaml]
runs: 20
time_limit_s: 1.0
seed: 1
