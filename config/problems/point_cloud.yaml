# Five square pillars (0.5 m, 6 m tall) from a point cloud voxelised at 0.25 m; one stands on
# the direct line. Over the top (z > 6) or between them both work.
world:
  bounds: {min: [0, 0, 0], max: [10, 10, 10]}
  resolution_m: 0.25
  point_cloud: {file: ../worlds/pillars.pcd, resolution_m: 0.25}
robot: {shape: sphere, radius_m: 0.3}
start: [1, 5, 3]
goal: [9, 5, 3]
