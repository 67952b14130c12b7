#pragma once
// Crop and downsample in one pass (internal to the cloud pipeline): voxel centroids of the points
// inside the crop sphere, accumulated as the points stream by, on a dense grid fixed by the
// sphere's bounding box. No cropped cloud is built, and no pass computes the points' bounds.
//
// The voxels and centroids are those of denseVoxelDownsample (and so pcl::VoxelGrid's): the
// same float floor of coordinate times inverse leaf, float sums in the order the points are
// added, one division per voxel, voxels in the order first reached. Only the grid's extent
// differs, which does not change a voxel's index in world coordinates.
#include "pcl_stages.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

namespace mavplan::perception::detail {

class SphereVoxels {
 public:
  // Starts a cloud: the grid covers the box of the sphere (`centre`, `radius`) at `leaf`.
  // False, and nothing to add, when that box has more than kMaxDenseCells voxels.
  bool begin(const Eigen::Vector3f& centre, float radius, float leaf);

  // Adds the points of `cloud` (world frame) within the crop sphere: |w - centre|² <= radius2,
  // computed in float exactly as the unfused crop computes it, so both keep the same points.
  void addInside(const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3f& centre, float radius2);

  // The centroids into `out` (replacing it); clears the grid for the next begin().
  void finish(Cloud& out);

  std::size_t points() const { return points_; }  // added since begin()

 private:
  static constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::int64_t cellOf(const Eigen::Vector3f& w) const {
    std::int64_t cell = 0;
    for (int a = 2; a >= 0; --a) {
      // Clamped for safety; the spare voxel round the box means no point inside needs it.
      std::int64_t i = floorIndex(w[a]) - first_[a];
      i = i < 0 ? 0 : i >= n_[a] ? n_[a] - 1 : i;
      cell = cell * n_[a] + i;
    }
    return cell;
  }
  // floor(x * inverse leaf) as pcl::VoxelGrid computes it, without a libm call.
  std::int64_t floorIndex(float x) const {
    const float v = x * inverse_leaf_;
    const auto i = static_cast<std::int64_t>(v);
    return i - (v < static_cast<float>(i));
  }

  float inverse_leaf_ = 1.0f;
  std::int64_t first_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};
  std::size_t points_ = 0;
  std::vector<std::uint32_t> slot_of_cell_;  // kUnused, or the voxel's index in sums_
  std::vector<std::uint32_t> touched_;       // cells reached since begin(), to reset them
  struct Sum {
    float x, y, z, count;
  };
  std::vector<Sum> sums_;  // per voxel reached, in order: coordinate sums and point count
};

}  // namespace mavplan::perception::detail
