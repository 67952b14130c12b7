#include <mavplan/perception/pipeline_config.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace mavplan::perception {

namespace {

constexpr double kTiny = 1e-9;  // "> 0" as an inclusive lower bound for ConfigNode::asDouble

// The crop sphere bounds the voxel grid's extent, so this bounds the voxel count per axis. It
// is far beyond anything a planner could use and keeps the slab-split voxel grid (see
// cloud_pipeline.cpp) within PCL's int index even for one slab of one voxel.
constexpr double kMaxVoxelsPerAxis = 20000.0;

[[noreturn]] void bad(const std::string& field, const std::string& what, double value) {
  std::ostringstream out;
  out << "perception config: " << field << " " << what << " (got " << value << ")";
  throw ConfigError(out.str());
}

}  // namespace

const char* toString(GroundRemoval method) {
  switch (method) {
    case GroundRemoval::None:
      return "none";
    case GroundRemoval::Height:
      return "height";
    case GroundRemoval::Ransac:
      return "ransac";
    case GroundRemoval::RangeImage:
      return "range_image";
  }
  return "?";
}

const char* toString(VoxelFilter filter) { return filter == VoxelFilter::Dense ? "dense" : "pcl"; }

void validate(const PipelineConfig& c) {
  auto positive = [](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) bad(name, "must be a finite number > 0", v);
  };
  auto nonNegative = [](const char* name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) bad(name, "must be a finite number >= 0", v);
  };
  if (c.merge_scans < 1 || c.merge_scans > 1000)
    bad("merge_scans", "must be in [1, 1000]", static_cast<double>(c.merge_scans));
  positive("obs_avoid_distance_m", c.obs_avoid_distance_m);
  nonNegative("min_range_m", c.min_range_m);
  positive("resolution_m", c.resolution_m);
  nonNegative("merge_margin_m", c.merge_margin_m);
  if (c.min_range_m >= c.obs_avoid_distance_m)
    bad("min_range_m", "must be smaller than obs_avoid_distance_m", c.min_range_m);
  if (2.0 * c.obs_avoid_distance_m / c.resolution_m > kMaxVoxelsPerAxis)
    bad("resolution_m",
        "is too small for obs_avoid_distance_m: 2 * obs_avoid_distance_m / resolution_m must be <= 20000",
        c.resolution_m);
  if (!std::isfinite(c.ground_height_m)) bad("ground_height_m", "must be finite", c.ground_height_m);
  positive("ransac_distance_m", c.ransac_distance_m);
  if (!(c.ransac_max_tilt_deg >= 0.0 && c.ransac_max_tilt_deg < 90.0))
    bad("ransac_max_tilt_deg", "must be in [0, 90)", c.ransac_max_tilt_deg);
  if (c.ransac_max_iterations < 1) bad("ransac_max_iterations", "must be >= 1", c.ransac_max_iterations);
  if (c.ransac_min_inliers < 3) bad("ransac_min_inliers", "must be >= 3", c.ransac_min_inliers);
  if (!(c.range_max_slope_deg > 0.0 && c.range_max_slope_deg < 90.0))
    bad("range_max_slope_deg", "must be in (0, 90)", c.range_max_slope_deg);
  nonNegative("range_max_step_m", c.range_max_step_m);
  if (c.lidar.rings < 1 || c.lidar.rings > 1024) bad("lidar.rings", "must be in [1, 1024]", c.lidar.rings);
  if (!(c.lidar.min_elevation_deg >= -90.0 && c.lidar.min_elevation_deg <= 90.0))
    bad("lidar.min_elevation_deg", "must be in [-90, 90]", c.lidar.min_elevation_deg);
  if (!(c.lidar.max_elevation_deg >= -90.0 && c.lidar.max_elevation_deg <= 90.0))
    bad("lidar.max_elevation_deg", "must be in [-90, 90]", c.lidar.max_elevation_deg);
  if (c.lidar.rings > 1 && !(c.lidar.max_elevation_deg > c.lidar.min_elevation_deg))
    bad("lidar.max_elevation_deg", "must be greater than lidar.min_elevation_deg", c.lidar.max_elevation_deg);
  if (!(c.lidar.azimuth_resolution_deg >= 0.01 && c.lidar.azimuth_resolution_deg <= 360.0))
    bad("lidar.azimuth_resolution_deg", "must be in [0.01, 360]", c.lidar.azimuth_resolution_deg);
  if (c.outlier_neighbours < 1) bad("outlier_neighbours", "must be >= 1", c.outlier_neighbours);
  positive("outlier_stddev", c.outlier_stddev);
}

PipelineConfig readPipelineConfig(const ConfigNode& node) {
  PipelineConfig c;
  if (node.isNull()) return c;
  node.allowOnly({"merge_scans", "obs_avoid_distance_m", "min_range_m", "resolution_m", "merge_margin_m",
                  "voxel_filter", "ground", "outliers", "lidar"});
  c.merge_scans = static_cast<std::size_t>(node.getInt("merge_scans", 3, 1, 1000));
  c.obs_avoid_distance_m = node.getDouble("obs_avoid_distance_m", c.obs_avoid_distance_m, kTiny, 1e4);
  c.min_range_m = node.getDouble("min_range_m", c.min_range_m, 0.0, 1e4);
  c.resolution_m = node.getDouble("resolution_m", c.resolution_m, kTiny, 1e3);
  c.merge_margin_m = node.getDouble("merge_margin_m", c.merge_margin_m, 0.0, 1e4);
  if (auto filter = node.optional("voxel_filter"))
    c.voxel_filter = filter->asChoice({"dense", "pcl"}) == "pcl" ? VoxelFilter::Pcl : VoxelFilter::Dense;
  // Cross-field checks point at the field that has to change.
  if (c.min_range_m >= c.obs_avoid_distance_m)
    node.required("min_range_m").fail("must be smaller than obs_avoid_distance_m");
  if (2.0 * c.obs_avoid_distance_m / c.resolution_m > kMaxVoxelsPerAxis)
    (node.has("resolution_m") ? node.required("resolution_m") : node)
        .fail("2 * obs_avoid_distance_m / resolution_m must be <= 20000 (voxels across the crop sphere)");

  if (auto ground = node.optional("ground")) {
    // The method decides which keys are valid: a key of another method is a typo or a
    // misunderstanding, so it is an error rather than silently unused.
    const std::string method =
        ground->required("method").asChoice({"none", "height", "ransac", "range_image"});
    if (method == "none") {
      ground->allowOnly({"method"});
      c.ground = GroundRemoval::None;
    } else if (method == "height") {
      ground->allowOnly({"method", "height_m"});
      c.ground = GroundRemoval::Height;
      c.ground_height_m = ground->getDouble("height_m", c.ground_height_m, -1e6, 1e6);
    } else if (method == "ransac") {
      ground->allowOnly({"method", "distance_m", "max_tilt_deg", "max_iterations", "min_inliers"});
      c.ground = GroundRemoval::Ransac;
      c.ransac_distance_m = ground->getDouble("distance_m", c.ransac_distance_m, kTiny, 100.0);
      c.ransac_max_tilt_deg = ground->getDouble("max_tilt_deg", c.ransac_max_tilt_deg, 0.0, 89.9);
      c.ransac_max_iterations =
          static_cast<int>(ground->getInt("max_iterations", c.ransac_max_iterations, 1, 1000000));
      c.ransac_min_inliers =
          static_cast<int>(ground->getInt("min_inliers", c.ransac_min_inliers, 3, 100000000));
    } else {
      ground->allowOnly({"method", "max_slope_deg", "max_step_m"});
      c.ground = GroundRemoval::RangeImage;
      c.range_max_slope_deg = ground->getDouble("max_slope_deg", c.range_max_slope_deg, 0.1, 89.9);
      c.range_max_step_m = ground->getDouble("max_step_m", c.range_max_step_m, 0.0, 100.0);
    }
  }

  if (auto outliers = node.optional("outliers")) {
    outliers->allowOnly({"enabled", "neighbours", "stddev"});
    c.outlier_removal = outliers->getBool("enabled", c.outlier_removal);
    c.outlier_neighbours = static_cast<int>(outliers->getInt("neighbours", c.outlier_neighbours, 1, 1000));
    c.outlier_stddev = outliers->getDouble("stddev", c.outlier_stddev, kTiny, 1e3);
  }

  if (auto lidar = node.optional("lidar")) {
    lidar->allowOnly({"rings", "min_elevation_deg", "max_elevation_deg", "azimuth_resolution_deg"});
    c.lidar.rings = static_cast<int>(lidar->getInt("rings", c.lidar.rings, 1, 1024));
    c.lidar.min_elevation_deg = lidar->getDouble("min_elevation_deg", c.lidar.min_elevation_deg, -90.0, 90.0);
    c.lidar.max_elevation_deg = lidar->getDouble("max_elevation_deg", c.lidar.max_elevation_deg, -90.0, 90.0);
    c.lidar.azimuth_resolution_deg =
        lidar->getDouble("azimuth_resolution_deg", c.lidar.azimuth_resolution_deg, 0.01, 360.0);
    if (c.lidar.rings > 1 && !(c.lidar.max_elevation_deg > c.lidar.min_elevation_deg))
      (lidar->has("max_elevation_deg") ? lidar->required("max_elevation_deg") : *lidar)
          .fail("max_elevation_deg must be greater than min_elevation_deg");
  }
  validate(c);  // anything not caught above still gets a clear message
  return c;
}

}  // namespace mavplan::perception
