#pragma once
// Ground labelling on the lidar's range image (Himmelsbach et al. 2010, Bogoslavskyi and
// Stachniss 2016): each point gets its ring (from its elevation) and column (from its azimuth)
// in the *sensor* frame; each column is then walked from the lowest ring upwards and a return
// is ground when the slope from the last ground return is small. Internal to
// mavplan_perception; no PCL.
#include <mavplan/perception/pipeline_config.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace mavplan::perception::detail {

class RangeImageGround {
 public:
  explicit RangeImageGround(const PipelineConfig& config);

  // Cell (column * rings + ring) of a sensor-frame point, or -1 if its elevation is outside
  // the lidar's rings (such a point is never ground). `range_m` is its norm.
  std::int32_t cellOf(const Eigen::Vector3f& p, float range_m) const;

  // Labels one scan. `points` are sensor-frame points, `cell[i]` their cellOf() or -1 to
  // skip (dropped points); `world_from_sensor` levels the slopes so a tilted vehicle works.
  // On return `ground[i]` is 1 for ground points. Each cell is represented by its nearest
  // return (what a range image stores); other points of a ground cell are ground when within
  // max_step_m of its height.
  void label(const std::vector<Eigen::Vector3f>& points, const std::vector<std::int32_t>& cell,
             const Eigen::Matrix3f& world_from_sensor, std::vector<std::uint8_t>& ground);

 private:
  int rings_;
  int columns_;
  float min_elevation_rad_;
  float ring_spacing_rad_;  // 0 for a single ring
  float azimuth_resolution_rad_;
  float tan_max_slope_;
  float max_step_m_;
  // Reused between scans (sized rings_ * columns_): nearest return per cell and its label.
  std::vector<std::int32_t> representative_;
  std::vector<float> representative_range_;
  std::vector<std::uint8_t> cell_ground_;
};

}  // namespace mavplan::perception::detail
