# Around or over a slab in a 10 m cube, between a few other boxes.
world: ../worlds/boxes.yaml
robot: {shape: sphere, radius_m: 0.3}
start: [1, 5, 5]
goal: [9, 5, 5]
