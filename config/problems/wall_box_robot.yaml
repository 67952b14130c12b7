# A box-shaped robot (0.8 x 0.8 x 0.4 m) through a 1.6 x 1.2 m hole in a wall at x = 5. The
# hole spans y 6-7.6 and z 2-3.2; the wall closes the whole 10 x 10 x 5 m volume otherwise.
world:
  bounds: {min: [0, 0, 0], max: [10, 10, 5]}
  resolution_m: 0.1
  obstacles:
    - {type: box, center: [5, 3, 2.5], size: [0.3, 6, 5]}      # y 0-6
    - {type: box, center: [5, 8.8, 2.5], size: [0.3, 2.4, 5]}  # y 7.6-10
    - {type: box, center: [5, 6.8, 1], size: [0.3, 1.6, 2]}    # below the hole, z 0-2
    - {type: box, center: [5, 6.8, 4.1], size: [0.3, 1.6, 1.8]}  # above the hole, z 3.2-5
robot: {shape: box, size_m: [0.8, 0.8, 0.4]}
start: [2, 5, 2.5]
goal: [8, 5, 2.5]
