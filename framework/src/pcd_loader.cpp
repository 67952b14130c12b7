#include "pcd_loader.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <stdexcept>

namespace mavplan::detail {

namespace {

bool hasField(const pcl::PCLPointCloud2& header, const std::string& name) {
  return std::any_of(header.fields.begin(), header.fields.end(),
                     [&](const auto& f) { return f.name == name; });
}

}  // namespace

std::vector<Vec3> loadPcdPoints(const std::string& path) {
  // Check the header first: PCL 1.13 crashes reading a file whose header has no FIELDS (any
  // non-PCD text), and silently yields zeros for a cloud without x, y, z.
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_offset = 0;
  if (reader.readHeader(path, header, origin, orientation, version, data_type, data_offset) != 0)
    throw std::runtime_error("cannot read point cloud file " + path + " (not a valid .pcd header)");
  if (!hasField(header, "x") || !hasField(header, "y") || !hasField(header, "z"))
    throw std::runtime_error("cannot read point cloud file " + path + " (needs fields x, y and z)");
  if (static_cast<std::size_t>(header.width) * header.height == 0) return {};

  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (reader.read(path, cloud) != 0)
    throw std::runtime_error("cannot read point cloud file " + path + " (corrupt or truncated .pcd)");
  std::vector<Vec3> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud.points) points.emplace_back(p.x, p.y, p.z);
  return points;
}

}  // namespace mavplan::detail
