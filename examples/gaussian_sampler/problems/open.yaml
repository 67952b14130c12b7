# An open box with one pillar beside the straight line: the target trajectory is the straight
# line (the default), so the Gaussian tube and the ellipsoid cover nearly the same region.
world:
  bounds: {min: [0, 0, 0], max: [20, 10, 5]}
  resolution_m: 0.1
  obstacles:
    - {type: cylinder, center: [10, 4.2, 2.5], radius: 0.5, height: 5}
robot: {shape: sphere, radius_m: 0.3}
start: [1, 5, 2.5]
goal: [19, 5, 2.5]
