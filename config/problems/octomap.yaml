# A wall across the 10 m cube (an OctoMap, 0.2 m voxels) with a 2 x 2 m gap at y 6.6-8.6, z 4-6.
world:
  bounds: {min: [0, 0, 0], max: [10, 10, 10]}
  resolution_m: 0.2
  octomap: ../worlds/wall_gap.bt
robot: {shape: sphere, radius_m: 0.3}
start: [2, 5, 5]
goal: [8, 5, 5]
