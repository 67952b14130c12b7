# A wall across the box with one 2 m window off the straight line: the greedy connection
# succeeds as soon as a vertex sees the goal through the window.
world:
  bounds: {min: [0, 0, 0], max: [10, 10, 5]}
  resolution_m: 0.1
  obstacles:
    - {type: box, center: [5, 3.5, 2.5], size: [0.4, 7, 5]}     # y 0..7
    - {type: box, center: [5, 9.5, 2.5], size: [0.4, 1, 5]}     # y 9..10: the window is y 7..9
robot: {shape: sphere, radius_m: 0.3}
start: [1, 5, 2.5]
goal: [9, 5, 2.5]
