#include <mavplan/input_file.hpp>
#include "octree_file.hpp"
#include "pcd_loader.hpp"

#include <mavplan/map_file.hpp>

#include <bzlib.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace mavplan {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The whole file as text, bzip2-decompressed when the name ends in ".bz2".
std::string readText(const std::string& path) {
  checkInputFile(path, kMaxDataFileBytes, "scan file");
  if (!endsWith(path, ".bz2")) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw std::runtime_error(path + ": cannot open");
  int error = BZ_OK;
  BZFILE* bz = BZ2_bzReadOpen(&error, file.get(), 0, 0, nullptr, 0);
  if (error != BZ_OK) throw std::runtime_error(path + ": not a bzip2 file");
  std::string text;
  char buffer[1 << 16];
  while (error == BZ_OK) {
    const int n = BZ2_bzRead(&error, bz, buffer, sizeof buffer);
    if (n > 0) text.append(buffer, static_cast<std::size_t>(n));
  }
  BZ2_bzReadClose(nullptr, bz);
  if (error != BZ_STREAM_END) throw std::runtime_error(path + ": corrupt bzip2 data");
  return text;
}

Pose poseFromRpy(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose pose;
  pose.position = Vec3(x, y, z);
  pose.orientation = Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                     Eigen::AngleAxisd(roll, Vec3::UnitX());
  return pose;
}

}  // namespace

std::vector<Scan> readScanDat(const std::string& path) {
  const std::string text = readText(path);
  std::vector<Scan> scans;
  std::istringstream in(text);
  std::string line;
  std::size_t line_no = 0;
  Eigen::Isometry3d to_world = Eigen::Isometry3d::Identity();
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#' || line[0] == ' ') continue;
    std::istringstream fields(line);
    const auto where = [&] { return path + ":" + std::to_string(line_no) + ": "; };
    if (line.compare(0, 4, "NODE") == 0) {
      std::string tag;
      double v[6];
      fields >> tag >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5];
      if (!fields || tag != "NODE")
        throw std::runtime_error(where() + "expected 'NODE x y z roll pitch yaw', got '" + line + "'");
      Scan scan;
      scan.sensor_pose = poseFromRpy(v[0], v[1], v[2], v[3], v[4], v[5]);
      to_world = Eigen::Translation3d(scan.sensor_pose.position) * scan.sensor_pose.orientation;
      scans.push_back(std::move(scan));
      continue;
    }
    double x, y, z;
    fields >> x >> y >> z;
    if (!fields) throw std::runtime_error(where() + "expected a point 'x y z', got '" + line + "'");
    if (scans.empty()) scans.emplace_back();  // points before any NODE: a scan at the origin
    scans.back().cloud.points.push_back((to_world * Vec3(x, y, z)).cast<float>());
  }
  return scans;
}

std::vector<Eigen::Vector3f> readOctomapOccupied(const std::string& path) {
  const std::unique_ptr<octomap::OcTree> tree = detail::readOctreeFile(path);  // octree_file.hpp
  const double res = tree->getResolution();
  // A pruned leaf covers (size/res)^3 voxels: each is emitted, so maps see the tree's
  // resolution. Counted first: one pruned node near the root would be 2^45 voxels.
  constexpr std::size_t kMaxVoxels = 50'000'000;
  std::size_t total = 0;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it)
    if (tree->isNodeOccupied(*it)) {
      const std::size_t n = std::max<std::size_t>(1, std::lround(it.getSize() / res));
      total += n * n * n;
      if (total > kMaxVoxels)
        throw std::runtime_error(path + ": expands to more than 50,000,000 occupied voxels at " +
                                 std::to_string(res) + " m");
    }
  std::vector<Eigen::Vector3f> centres;
  centres.reserve(total);
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    const int n = std::max(1, static_cast<int>(std::lround(it.getSize() / res)));
    const double first = -0.5 * it.getSize() + 0.5 * res;
    const octomap::point3d c = it.getCoordinate();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          centres.emplace_back(c.x() + first + i * res, c.y() + first + j * res, c.z() + first + k * res);
  }
  return centres;
}

MapFillStats fillMapFromFile(ObstacleMap& map, const std::string& path, const Pose& sensor_pose) {
  MapFillStats stats;
  const auto insertOne = [&](PointCloud cloud, const Pose& pose) {
    stats.points += cloud.points.size();
    ++stats.scans;
    map.insert(cloud, pose);
  };
  if (endsWith(path, ".pcd")) {
    PointCloud cloud;
    for (const Vec3& p : detail::loadPcdPoints(path)) cloud.points.push_back(p.cast<float>());
    insertOne(std::move(cloud), sensor_pose);
  } else if (endsWith(path, ".bt") || endsWith(path, ".ot")) {
    PointCloud cloud;
    cloud.points = readOctomapOccupied(path);
    insertOne(std::move(cloud), sensor_pose);
  } else if (endsWith(path, ".dat") || endsWith(path, ".dat.bz2")) {
    for (Scan& scan : readScanDat(path)) insertOne(std::move(scan.cloud), scan.sensor_pose);
  } else {
    throw std::runtime_error(path + ": unknown map file type (expected .pcd, .bt, .ot, .dat or .dat.bz2)");
  }
  return stats;
}

}  // namespace mavplan
