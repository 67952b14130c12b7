#pragma once
// The lidar cloud pipeline of the paper's cloud thread: sensor frame -> world frame, merge the
// last N scans, crop a sphere around the vehicle, drop self hits, voxel-grid downsample, remove
// ground and (optionally) outliers. PCL does the heavy lifting behind a pimpl, so this header
// stays PCL-free.
//
// Per scan (in process()):
//   1. transform: drop NaN/Inf (counted), drop points within min_range_m of the sensor
//      (counted; measured in the sensor frame), range-image ground labelling when configured
//      (it needs the sensor-frame ring and azimuth of each point), rotate + translate to world,
//      keep points within obs_avoid_distance_m + merge_margin_m of the crop centre.
//   2. merge: the scan enters a fixed-size circular buffer of the last merge_scans scans
//      (world frame, already filtered: raw points minus the above).
//   3. crop: points of all buffered scans within obs_avoid_distance_m of the *current* crop
//      centre (the paper merges in the world frame, then extracts around the current pose).
//   4. downsample: voxel centroids at resolution_m (pcl::VoxelGrid's voxels and centroids; the
//      default dense filter accumulates them during the crop, one pass, no cropped cloud).
//   5. ground: height threshold or RANSAC plane on the voxel cloud (range_image ran in 1).
//   6. outliers: pcl::StatisticalOutlierRemoval, if enabled.
//
// Not thread-safe: one owner (the cloud thread) calls process(); results are plain values.
#include <mavplan/geometry.hpp>
#include <mavplan/map.hpp>
#include <mavplan/perception/pipeline_config.hpp>

#include <cstddef>
#include <memory>
#include <optional>

namespace mavplan::perception {

// Wall time of each stage of one process() call (ms, steady_clock). ground_ms includes the
// range-image labelling done in the transform pass.
struct StageTimings {
  double transform_ms = 0.0;
  double merge_ms = 0.0;
  double crop_ms = 0.0;
  double downsample_ms = 0.0;
  double ground_ms = 0.0;
  double outlier_ms = 0.0;
  double total_ms = 0.0;
};

struct PipelineResult {
  PointCloud cloud;  // world frame, processed; stamp_s copied from the input scan
  StageTimings timings;
  std::size_t input_points = 0;       // points in this scan
  std::size_t nonfinite_dropped = 0;  // points of this scan with a NaN or Inf coordinate
  std::size_t min_range_dropped = 0;  // points of this scan closer than min_range_m
  // range_image: raw points of this scan labelled ground; height/ransac: voxel centroids removed.
  std::size_t ground_removed = 0;
  std::size_t outliers_removed = 0;  // voxel centroids removed by the outlier filter
  std::size_t merged_points = 0;     // points of all buffered scans inside the crop sphere
};

class CloudPipeline {
 public:
  // Throws ConfigError if `config` is invalid (see validate()).
  explicit CloudPipeline(PipelineConfig config);
  ~CloudPipeline();
  CloudPipeline(CloudPipeline&&) noexcept;
  CloudPipeline& operator=(CloudPipeline&&) noexcept;
  CloudPipeline(const CloudPipeline&) = delete;
  CloudPipeline& operator=(const CloudPipeline&) = delete;

  // One lidar scan in the sensor frame + the sensor pose in the world (full SE(3)).
  // Crop centre = sensor_pose.position unless `vehicle_position` is given.
  PipelineResult process(const PointCloud& sensor_frame, const Pose& sensor_pose,
                         std::optional<Vec3> vehicle_position = std::nullopt);

  void reset();  // clears the merge buffer

  std::size_t bufferedScans() const;  // scans currently in the merge buffer (<= merge_scans)
  const PipelineConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavplan::perception
