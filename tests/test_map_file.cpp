// Filling maps from files: OctoMap's scan.dat text format (the real 88,206-point scan that
// liboctomap-dev ships, decompressed at test time into the build tree), .bt trees and .pcd.
#include <mavplan/map_file.hpp>
#include <mavplan/plugin_loader.hpp>

#include <octomap/OcTree.h>

#include <cstdlib>
#include <fstream>

#include "test_helpers.hpp"

using namespace mavplan;
using mavplan::test::messageOf;
using mavplan::test::writeTestFile;

namespace {

const char* kRealScan = "/usr/share/doc/liboctomap-dev/examples/data/scan.dat.bz2";

// A map that records what it was given.
struct RecordingMap : ObstacleMap {
  std::vector<std::pair<PointCloud, Pose>> inserts;
  void insert(const PointCloud& cloud, const Pose& pose) override { inserts.emplace_back(cloud, pose); }
  ObstacleQueryPtr snapshot() const override { return nullptr; }
};

TEST(ScanDat, ReadsTheRealOctomapScan) {
  std::ifstream probe(kRealScan);
  if (!probe) GTEST_SKIP() << kRealScan << " missing (liboctomap-dev)";
  // Decompressed with bzip2 into the build tree, and read compressed directly: same result.
  const std::string plain = std::string(MAVPLAN_TEST_DATA_DIR) + "/scan.dat";
  ASSERT_EQ(std::system(("bzip2 -dc " + std::string(kRealScan) + " > " + plain).c_str()), 0);
  for (const std::string& path : {plain, std::string(kRealScan)}) {
    const std::vector<Scan> scans = readScanDat(path);
    ASSERT_EQ(scans.size(), 1u);
    EXPECT_EQ(scans[0].cloud.points.size(), 88206u);
    EXPECT_TRUE(scans[0].sensor_pose.position.isZero());
    EXPECT_NEAR(scans[0].cloud.points[0].x(), -0.0434742f, 1e-6f);  // first line of the file
    EXPECT_NEAR(scans[0].cloud.points[0].y(), -4.82982f, 1e-6f);
  }
}

TEST(ScanDat, NodesGivePosesAndTransformPoints) {
  const std::string path = writeTestFile("two_nodes.dat",
                                         "# comment\n"
                                         "NODE 1 2 3 0 0 1.5707963267948966\n"
                                         "1 0 0\n"
                                         "\n"
                                         "NODE 0 0 0 0 0 0\n"
                                         "0.5 0.5 0.5\n"
                                         "1 1 1\n");
  const std::vector<Scan> scans = readScanDat(path);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_TRUE(scans[0].sensor_pose.position.isApprox(Vec3(1, 2, 3)));
  ASSERT_EQ(scans[0].cloud.points.size(), 1u);
  // Yaw 90 deg turns the local x axis onto world y, then the pose translates.
  EXPECT_TRUE(scans[0].cloud.points[0].isApprox(Eigen::Vector3f(1, 3, 3), 1e-6f));
  EXPECT_EQ(scans[1].cloud.points.size(), 2u);
}

TEST(ScanDat, MalformedLinesNameFileAndLine) {
  const std::string bad_point = writeTestFile("bad_point.dat", "NODE 0 0 0 0 0 0\n1 2\n");
  EXPECT_CONTAINS(messageOf<std::runtime_error>([&] { readScanDat(bad_point); }), "bad_point.dat:2");
  const std::string bad_node = writeTestFile("bad_node.dat", "NODE 0 0 zero 0 0 0\n");
  EXPECT_CONTAINS(messageOf<std::runtime_error>([&] { readScanDat(bad_node); }), "bad_node.dat:1");
  EXPECT_CONTAINS(messageOf<std::runtime_error>([&] { readScanDat("/nonexistent/scan.dat"); }),
                  "scan file /nonexistent/scan.dat: file not found");
  // Not a regular file: refused before any read (a FIFO would block, /dev/zero never ends).
  EXPECT_CONTAINS(messageOf<std::runtime_error>([&] { readScanDat("/dev/zero"); }), "is a device");
  const std::string not_bz2 = writeTestFile("fake.dat.bz2", "1 2 3\n");
  EXPECT_CONTAINS(messageOf<std::runtime_error>([&] { readScanDat(not_bz2); }), "bzip2");
}

TEST(MapFile, FillsFromScanDatBtAndPcdAndRejectsUnknownTypes) {
  RecordingMap map;
  const std::string dat = writeTestFile("fill.dat", "NODE 0 0 1 0 0 0\n1 0 0\n2 0 0\n");
  MapFillStats stats = fillMapFromFile(map, dat);
  EXPECT_EQ(stats.scans, 1u);
  EXPECT_EQ(stats.points, 2u);
  ASSERT_EQ(map.inserts.size(), 1u);
  EXPECT_TRUE(map.inserts[0].second.position.isApprox(Vec3(0, 0, 1)));

  // A .bt with one pruned 2x2x2 block of 0.1 m voxels and one single voxel: 9 centres.
  octomap::OcTree tree(0.1);
  for (double x : {0.05, 0.15})
    for (double y : {0.05, 0.15})
      for (double z : {0.05, 0.15}) tree.updateNode(x, y, z, true);
  tree.updateNode(1.05, 0.05, 0.05, true);
  tree.prune();
  const std::string bt = std::string(MAVPLAN_TEST_DATA_DIR) + "/fill.bt";
  ASSERT_TRUE(tree.writeBinary(bt));
  const std::vector<Eigen::Vector3f> centres = readOctomapOccupied(bt);
  EXPECT_EQ(centres.size(), 9u);
  map.inserts.clear();
  stats = fillMapFromFile(map, bt);
  EXPECT_EQ(stats.points, 9u);

  const std::string pcd = std::string(MAVPLAN_SOURCE_DIR) + "/config/worlds/pillars.pcd";
  map.inserts.clear();
  stats = fillMapFromFile(map, pcd);
  EXPECT_EQ(stats.scans, 1u);
  EXPECT_GT(stats.points, 0u);

  EXPECT_CONTAINS(messageOf<std::runtime_error>([&] { fillMapFromFile(map, "cloud.xyz"); }),
                  "unknown map file type");
}

// The real scan through a real backend: the map ends up with obstacles around the sensor.
TEST(MapFile, RealScanFillsTheRTreeMap) {
  std::ifstream probe(kRealScan);
  if (!probe) GTEST_SKIP() << kRealScan << " missing";
  const PluginCatalog catalog(PluginCatalog::searchPath());
  const PluginEntry& entry = catalog.find(PluginKind::Map, "mavplan::RTreeMap");
  const auto map = makeMap(entry, defaultParamValues(entry.cls->params));
  const MapFillStats stats = fillMapFromFile(*map, kRealScan);
  EXPECT_EQ(stats.points, 88206u);
  const auto n = map->snapshot()->nearestObstacle(Vec3::Zero());
  ASSERT_TRUE(n.has_value());
  EXPECT_LT(n->distance_m, 10.0);
  EXPECT_FALSE(map->snapshot()->isFree(Vec3(-0.0434742, -4.82982, 0.499645), RobotBody::sphere(0.05)));
}

}  // namespace
