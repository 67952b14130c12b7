#include "pcd_loader.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <stdexcept>

namespace mavplan::detail {

std::vector<Vec3> loadPcdPoints(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (pcl::io::loadPCDFile<pcl::PointXYZ>(path, cloud) != 0)
    throw std::runtime_error("cannot read point cloud file " + path + " (not a valid .pcd with x, y, z fields)");
  std::vector<Vec3> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud.points) points.emplace_back(p.x, p.y, p.z);
  return points;
}

}  // namespace mavplan::detail
