# The lidar cloud pipeline (framework/perception/README.md has every parameter with its unit,
# default and meaning). The paper's setting: merge 3 scans, 5 m sphere, 0.2 m voxels.
perception:
  merge_scans: 3                 # last N scans merged (circular buffer)
  obs_avoid_distance_m: 5.0      # crop sphere radius around the vehicle
  min_range_m: 0.5               # self hits
  resolution_m: 0.2              # voxel-grid leaf
  merge_margin_m: 2.0            # buffered scans keep obs_avoid_distance_m + this around their pose
  ground: {method: range_image, max_slope_deg: 10, max_step_m: 0.3}
  # ground: {method: height, height_m: 0.3}
  # ground: {method: ransac, distance_m: 0.15, max_tilt_deg: 15, max_iterations: 200, min_inliers: 30}
  # ground: {method: none}
  outliers: {enabled: false, neighbours: 8, stddev: 1.0}
  lidar: {rings: 16, min_elevation_deg: -15, max_elevation_deg: 15, azimuth_resolution_deg: 0.2}   # VLP-16
