# Three walls with gaps on alternating sides; the target trajectory weaves through the gaps.
# The straight start-goal line (and the ellipsoid sampler's X_reduced around it) runs into
# every wall, so this is where sampling around the trajectory, not the straight line, pays off.
world:
  bounds: {min: [0, 0, 0], max: [20, 10, 5]}
  resolution_m: 0.1
  obstacles:
    - {type: box, center: [5, 3.5, 2.5], size: [0.4, 7, 5]}     # gap at y 7..10
    - {type: box, center: [10, 6.5, 2.5], size: [0.4, 7, 5]}    # gap at y 0..3
    - {type: box, center: [15, 3.5, 2.5], size: [0.4, 7, 5]}    # gap at y 7..10
robot: {shape: sphere, radius_m: 0.3}
start: [1, 5, 2.5]
goal: [19, 5, 2.5]
target_trajectory: [[1, 5, 2.5], [5, 8.5, 2.5], [10, 1.5, 2.5], [15, 8.5, 2.5], [19, 5, 2.5]]
