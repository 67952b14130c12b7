#include "pcl_stages.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace mavplan::perception::detail {

namespace {

// Half of PCL's limit: PCL sizes the grid from float extents, which can come out one voxel
// larger per axis than our integer count.
constexpr std::int64_t kVoxelBudget = std::numeric_limits<std::int32_t>::max() / 2;

// The same voxel index PCL computes (float floor of x * inverse leaf).
// Exactly floor() for any float product below 2^63 in magnitude (the crop bounds it far below),
// without a libm call: without SSE4.1, std::floor is not inlined and dominated the dense grid.
std::int64_t voxelIndex(float x, float inverse_leaf) {
  const float v = x * inverse_leaf;
  const auto i = static_cast<std::int64_t>(v);  // truncates toward zero
  return i - (v < static_cast<float>(i));
}

// Compacts `cloud` in place to the points where keep(i); returns how many were dropped.
// PCL filters give indices and this TU owns every point buffer it frees: a cloud resized inside
// a precompiled PCL library and freed here can disagree on Eigen's aligned allocator (it does
// under AddressSanitizer, where Eigen stops trusting malloc's alignment). For the same reason
// the voxel grid's output is reserved here, so PCL's resize never reallocates it.
template <class Keep>
std::size_t keepWhere(Cloud& cloud, Keep keep) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (keep(i)) cloud.points[k++] = cloud.points[i];
  const std::size_t removed = cloud.size() - k;
  cloud.points.resize(k);
  cloud.width = static_cast<std::uint32_t>(k);
  cloud.height = 1;
  return removed;
}

}  // namespace

void voxelDownsample(const Cloud::ConstPtr& in, float leaf_m, const Eigen::Vector3f& min,
                     const Eigen::Vector3f& max, Cloud& out) {
  out.clear();
  if (in->empty()) return;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setLeafSize(leaf_m, leaf_m, leaf_m);
  grid.setInputCloud(in);
  const float inverse_leaf = 1.0f / leaf_m;  // what PCL stores
  std::int64_t n[3];
  for (int a = 0; a < 3; ++a) n[a] = voxelIndex(max[a], inverse_leaf) - voxelIndex(min[a], inverse_leaf) + 2;
  // Reserved here so PCL's resize never reallocates: see keepWhere.
  out.points.reserve(in->size());
  if (n[0] * n[1] * n[2] <= kVoxelBudget) {
    grid.filter(out);
    return;
  }
  // Slabs of whole voxels along x: PCL's grid origin is floor(min / leaf), so each slab's
  // voxels coincide with the full grid's.
  const std::int64_t slab_voxels = std::max<std::int64_t>(1, kVoxelBudget / (n[1] * n[2]) - 2);
  const std::int64_t first = voxelIndex(min.x(), inverse_leaf);
  const std::size_t slabs = static_cast<std::size_t>((n[0] + slab_voxels - 1) / slab_voxels);
  std::vector<pcl::Indices> members(slabs);
  for (std::size_t i = 0; i < in->size(); ++i) {
    const std::int64_t s = (voxelIndex((*in)[i].x, inverse_leaf) - first) / slab_voxels;
    members[static_cast<std::size_t>(std::clamp<std::int64_t>(s, 0, slabs - 1))].push_back(
        static_cast<int>(i));
  }
  Cloud part;
  std::size_t largest = 0;
  for (const auto& m : members) largest = std::max(largest, m.size());
  part.points.reserve(largest);
  for (auto& m : members) {
    if (m.empty()) continue;
    grid.setIndices(std::make_shared<pcl::Indices>(std::move(m)));
    grid.filter(part);
    out.insert(out.end(), part.begin(), part.end());
  }
}

bool denseVoxelDownsample(const Cloud& in, float leaf_m, const Eigen::Vector3f& min,
                          const Eigen::Vector3f& max, DenseVoxelScratch& scratch, Cloud& out) {
  if (in.empty()) {  // (and min/max are meaningless)
    out.clear();
    return true;
  }
  const float inverse_leaf = 1.0f / leaf_m;
  std::int64_t first[3], n[3];
  for (int a = 0; a < 3; ++a) {
    first[a] = voxelIndex(min[a], inverse_leaf);
    n[a] = voxelIndex(max[a], inverse_leaf) - first[a] + 1;
  }
  if (n[0] * n[1] * n[2] > kMaxDenseCells) return false;
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  const std::size_t cells = static_cast<std::size_t>(n[0] * n[1] * n[2]);
  if (scratch.slot_of_cell.size() < cells) scratch.slot_of_cell.resize(cells, kUnused);
  scratch.touched.clear();
  scratch.sums.clear();
  for (const pcl::PointXYZ& p : in.points) {
    // Clamped: a point on the box's upper face can floor one past the last voxel in float.
    const std::int64_t ix = std::clamp<std::int64_t>(voxelIndex(p.x, inverse_leaf) - first[0], 0, n[0] - 1);
    const std::int64_t iy = std::clamp<std::int64_t>(voxelIndex(p.y, inverse_leaf) - first[1], 0, n[1] - 1);
    const std::int64_t iz = std::clamp<std::int64_t>(voxelIndex(p.z, inverse_leaf) - first[2], 0, n[2] - 1);
    const std::size_t cell = static_cast<std::size_t>((iz * n[1] + iy) * n[0] + ix);
    std::uint32_t& slot = scratch.slot_of_cell[cell];
    if (slot == kUnused) {
      slot = static_cast<std::uint32_t>(scratch.sums.size());
      scratch.sums.emplace_back(p.x, p.y, p.z, 1.0f);
      scratch.touched.push_back(static_cast<std::uint32_t>(cell));
    } else {
      scratch.sums[slot] += Eigen::Vector4f(p.x, p.y, p.z, 1.0f);
    }
  }
  out.clear();
  out.points.reserve(scratch.sums.size());
  for (const Eigen::Vector4f& s : scratch.sums) {
    const float count = s.w();
    out.points.emplace_back(s.x() / count, s.y() / count, s.z() / count);
  }
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = true;
  for (std::uint32_t cell : scratch.touched) scratch.slot_of_cell[cell] = kUnused;
  return true;
}

std::size_t removeBelowHeight(Cloud& cloud, double height_m) {
  const std::size_t before = cloud.size();
  const float h = static_cast<float>(height_m);
  cloud.points.erase(std::remove_if(cloud.points.begin(), cloud.points.end(),
                                    [h](const pcl::PointXYZ& p) { return p.z <= h; }),
                     cloud.points.end());
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  return before - cloud.size();
}

std::size_t removeRansacGround(Cloud::Ptr& cloud, const PipelineConfig& c, const Eigen::Vector3d& sensor) {
  if (cloud->size() < static_cast<std::size_t>(c.ransac_min_inliers)) return 0;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  // A plane within max_tilt of horizontal: a wall (the largest plane in a corridor) is never ground.
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(c.ransac_max_tilt_deg * M_PI / 180.0);
  seg.setDistanceThreshold(c.ransac_distance_m);
  seg.setMaxIterations(c.ransac_max_iterations);
  seg.setInputCloud(cloud);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients coefficients;
  seg.segment(*inliers, coefficients);
  if (inliers->indices.size() < static_cast<std::size_t>(c.ransac_min_inliers) ||
      coefficients.values.size() != 4)
    return 0;
  const double a = coefficients.values[0], b = coefficients.values[1], cz = coefficients.values[2],
               d = coefficients.values[3];
  if (std::abs(cz) < 1e-6) return 0;
  const double plane_z_at_sensor = -(a * sensor.x() + b * sensor.y() + d) / cz;
  if (!(plane_z_at_sensor < sensor.z())) return 0;

  std::vector<bool> is_inlier(cloud->size(), false);
  for (int i : inliers->indices) is_inlier[static_cast<std::size_t>(i)] = true;
  return keepWhere(*cloud, [&](std::size_t i) { return !is_inlier[i]; });
}

std::size_t removeOutliers(Cloud::Ptr& cloud, const PipelineConfig& c) {
  if (cloud->size() <= static_cast<std::size_t>(c.outlier_neighbours)) return 0;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud);
  sor.setMeanK(c.outlier_neighbours);
  sor.setStddevMulThresh(c.outlier_stddev);
  pcl::Indices kept;  // indices, not a cloud: see keepWhere
  sor.filter(kept);
  std::vector<bool> keep(cloud->size(), false);
  for (int i : kept) keep[static_cast<std::size_t>(i)] = true;
  return keepWhere(*cloud, [&](std::size_t i) { return keep[i]; });
}

}  // namespace mavplan::perception::detail
