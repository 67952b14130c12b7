#pragma once
// Configuration of the lidar cloud pipeline (see framework/perception/README.md for the YAML
// shape and the parameter table). Plain data with defaults; `validate` and `readPipelineConfig`
// are the only ways values are checked, so a config built in code is checked like one read
// from YAML (CloudPipeline's constructor calls `validate`).
#include <mavplan/config.hpp>

#include <cstddef>

namespace mavplan::perception {

enum class GroundRemoval {
  None,       // keep everything
  Height,     // world z at or below ground_height_m is ground
  Ransac,     // pcl::SACSegmentation plane, at most ransac_max_tilt_deg off horizontal
  RangeImage  // per lidar column, walk the rings upwards; ground by slope between returns
};

// Geometry of a spinning multi-ring lidar (default: Velodyne VLP-16). The range-image ground
// method needs it to assign each point its ring (elevation) and column (azimuth).
struct LidarGeometry {
  int rings = 16;                       // number of laser rings (count)
  double min_elevation_deg = -15.0;     // elevation of the lowest ring (deg, sensor frame)
  double max_elevation_deg = 15.0;      // elevation of the highest ring (deg, sensor frame)
  double azimuth_resolution_deg = 0.2;  // horizontal angle between columns (deg)
};

// How voxel centroids are computed; both give the same voxels and centroids (tested).
enum class VoxelFilter {
  Dense,  // accumulate in a dense array over the crop's bounding box (~3x faster than PCL's
          //   sort); falls back to Pcl when that box has more than 4M voxels
  Pcl     // pcl::VoxelGrid (split into slabs where its int voxel index would overflow)
};

struct PipelineConfig {
  // --- merge, crop, range, downsample -------------------------------------------------------
  std::size_t merge_scans = 3;        // N last scans merged (fixed-size circular buffer; count)
  double obs_avoid_distance_m = 5.0;  // radius of the crop sphere around the vehicle (m; paper: 5)
  double min_range_m = 0.5;           // points closer than this to the sensor are self hits (m)
  double resolution_m = 0.2;          // voxel-grid leaf edge (m; paper: 0.2)
  // A buffered scan keeps only points within obs_avoid_distance_m + merge_margin_m of where it
  // was taken: this bounds memory and work, and is exact as long as the vehicle moves less than
  // merge_margin_m over the merge_scans scans in the buffer (m).
  double merge_margin_m = 2.0;
  VoxelFilter voxel_filter = VoxelFilter::Dense;

  // --- ground removal ------------------------------------------------------------------------
  GroundRemoval ground = GroundRemoval::Height;
  double ground_height_m = 0.3;       // Height: world z at or below this is ground (m)
  double ransac_distance_m = 0.15;    // Ransac: max point-to-plane distance of an inlier (m)
  double ransac_max_tilt_deg = 15.0;  // Ransac: max plane tilt from horizontal, so walls are
                                      //   never taken for ground (deg)
  int ransac_max_iterations = 200;    // Ransac: RANSAC iterations (count)
  int ransac_min_inliers = 30;        // Ransac: fewer inliers than this means "no ground" (count)
  double range_max_slope_deg = 10.0;  // RangeImage: max slope between consecutive ground
                                      //   returns of a column (deg)
  double range_max_step_m = 0.3;      // RangeImage: max height change to resume ground after
                                      //   an obstacle interrupted the column (m)
  LidarGeometry lidar;                // RangeImage: how points map to rings and columns

  // --- noise ---------------------------------------------------------------------------------
  bool outlier_removal = false;  // statistical outlier removal (pcl) on the voxel cloud
  int outlier_neighbours = 8;    // neighbours for the mean distance (count)
  double outlier_stddev = 1.0;   // threshold: mean + stddev * sigma (multiplier)
};

// Throws ConfigError naming the field and the accepted range for any bad value.
void validate(const PipelineConfig& config);

// Reads the map *under* the `perception:` key. Unknown keys, wrong types and bad values are
// ConfigErrors with file:line:col and key path. Absent keys keep their defaults.
PipelineConfig readPipelineConfig(const ConfigNode& node);

const char* toString(GroundRemoval method);
const char* toString(VoxelFilter filter);

}  // namespace mavplan::perception
