# The example sampler against the stock ellipsoid sampler (and uniform RRT*), same planners:
#   mavplan bench bench.yaml --out results
name: gaussian_vs_ellipsoid
kind: planning
planners_file: planners.yaml
planners: [rrtstar_gaussian, rrtstar_ellipsoid, rrtconnect_gaussian, rrtconnect_ellipsoid, rrtstar]
reference: rrtstar_ellipsoid
problems: [problems/*.yaml]
runs: 20
time_limit_s: 1.0
seed: 1
