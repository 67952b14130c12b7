# A forest of vertical trunks (radius 0.3 to 0.4 m, 5 m tall) in a 10 x 10 x 5 m volume.
# The trunks run the full height: the way through is between them.
world:
  bounds: {min: [0, 0, 0], max: [10, 10, 5]}
  resolution_m: 0.1
  obstacles:
    - {type: cylinder, center: [2, 1, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [4, 1, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [6, 1, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [8, 1, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [1, 3, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [3, 3, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [5, 3, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [7, 3, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [9, 3, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [2, 5, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [4, 5, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [6, 5, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [8, 5, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [1, 7, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [3, 7, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [5, 7, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [7, 7, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [9, 7, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [2, 9, 2.5], radius: 0.35, height: 5}
    - {type: cylinder, center: [4, 9, 2.5], radius: 0.4, height: 5}
    - {type: cylinder, center: [6, 9, 2.5], radius: 0.3, height: 5}
    - {type: cylinder, center: [8, 9, 2.5], radius: 0.35, height: 5}
robot: {shape: sphere, radius_m: 0.3}
start: [0.5, 5, 1.5]
goal: [9.5, 5, 1.5]
