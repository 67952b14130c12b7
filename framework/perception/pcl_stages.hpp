#pragma once
// The PCL stages of the cloud pipeline (internal: this header includes PCL, so it is never
// installed or included from a public header).
#include <mavplan/perception/pipeline_config.hpp>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mavplan::perception::detail {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// pcl::VoxelGrid at `leaf_m` into `out` (voxel centroids). PCL's VoxelGrid indexes voxels with
// an int and silently returns its input unchanged when the extent over the leaf exceeds it; the
// crop bounds the extent, and should it still be too large the cloud is split into slabs along
// x on voxel boundaries, each filtered on its own (same voxels, same centroids).
// `min`/`max` bound the points of `in`.
void voxelDownsample(const Cloud::ConstPtr& in, float leaf_m, const Eigen::Vector3f& min,
                     const Eigen::Vector3f& max, Cloud& out);

// The same voxels and centroids as pcl::VoxelGrid (same float floor of coordinate times
// inverse leaf, float centroid), accumulated in a dense array over the cloud's bounding box
// instead of PCL's sort of (voxel, point) pairs: about 3x faster on a cropped real scan.
// Returns false, leaving `out` untouched, when the box has more than kMaxDenseCells voxels
// (the caller then uses voxelDownsample). `scratch` is reused between calls.
struct DenseVoxelScratch {
  std::vector<std::uint32_t> slot_of_cell;  // kUnused or the voxel's index in `sums`
  std::vector<std::uint32_t> touched;       // cells used by the current call, to reset them
  std::vector<Eigen::Vector4f> sums;        // x, y, z sums and the count of each voxel
};
constexpr std::int64_t kMaxDenseCells = std::int64_t{1} << 22;  // 16 MB of slots
bool denseVoxelDownsample(const Cloud& in, float leaf_m, const Eigen::Vector3f& min,
                          const Eigen::Vector3f& max, DenseVoxelScratch& scratch, Cloud& out);

// Removes points with z <= height_m in place; returns how many.
std::size_t removeBelowHeight(Cloud& cloud, double height_m);

// Fits a near-horizontal plane (pcl::SACSegmentation, SACMODEL_PERPENDICULAR_PLANE about +z)
// and removes its inliers in place if there are at least ransac_min_inliers of them and the
// plane passes below `sensor` (a ceiling or table top above the sensor is not ground).
// Returns how many were removed.
std::size_t removeRansacGround(Cloud::Ptr& cloud, const PipelineConfig& config,
                               const Eigen::Vector3d& sensor);

// pcl::StatisticalOutlierRemoval in place; returns how many were removed. Clouds with no more
// points than outlier_neighbours are left alone (no statistics to compare against).
std::size_t removeOutliers(Cloud::Ptr& cloud, const PipelineConfig& config);

}  // namespace mavplan::perception::detail
