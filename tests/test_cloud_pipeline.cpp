// The lidar cloud pipeline: frames, crop, range, voxels, NaN handling, the merge buffer, the
// four ground methods on a synthetic lidar scene, outliers, big clouds and strict YAML.
#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/map_file.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "synthetic_lidar.hpp"
#include "test_helpers.hpp"

using namespace mavplan;
using namespace mavplan::perception;
using mavplan::test::LidarScene;

namespace {

Pose makePose(const Vec3& position, double roll, double pitch, double yaw) {
  Pose p;
  p.position = position;
  p.orientation = Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                  Eigen::AngleAxisd(roll, Vec3::UnitX());
  return p;
}

// A config that changes nothing but the frame: no ground removal, no min range, one scan,
// fine voxels, a big crop sphere.
PipelineConfig plainConfig() {
  PipelineConfig c;
  c.merge_scans = 1;
  c.obs_avoid_distance_m = 50.0;
  c.min_range_m = 0.0;
  c.resolution_m = 0.01;
  c.ground = GroundRemoval::None;
  return c;
}

PointCloud cloudOf(const std::vector<Eigen::Vector3f>& points) {
  PointCloud c;
  c.points = points;
  return c;
}

// Distance from `p` to the nearest point of `cloud` (infinity for an empty cloud).
double nearest(const PointCloud& cloud, const Eigen::Vector3f& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& q : cloud.points) best = std::min(best, static_cast<double>((q - p).norm()));
  return best;
}

using VoxelKey = std::tuple<long, long, long>;
// The voxel PCL assigns (float floor of coordinate times the float inverse leaf).
VoxelKey voxelOf(const Eigen::Vector3f& p, float leaf) {
  const float inv = 1.0f / leaf;
  return {static_cast<long>(std::floor(p.x() * inv)), static_cast<long>(std::floor(p.y() * inv)),
          static_cast<long>(std::floor(p.z() * inv))};
}

LidarScene scene();  // the synthetic ground scene, defined with the ground tests

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

}  // namespace

TEST(CloudPipeline, TransformsWithRotationAndTranslation) {
  CloudPipeline pipeline(plainConfig());
  const Pose pose = makePose(Vec3(10, -5, 2), 0.3, -0.4, 1.2);
  const std::vector<Eigen::Vector3f> sensor = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}, {1, 2, -1}, {-4, 0.5, 0.25}};
  const PipelineResult r = pipeline.process(cloudOf(sensor), pose);
  ASSERT_EQ(r.cloud.points.size(), sensor.size());
  // Expected world points from an independent rotation matrix (roll, pitch, yaw about fixed axes).
  const double cr = std::cos(0.3), sr = std::sin(0.3), cp = std::cos(-0.4), sp = std::sin(-0.4),
               cy = std::cos(1.2), sy = std::sin(1.2);
  Eigen::Matrix3d rz, ry, rx;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  for (const auto& p : sensor) {
    const Vec3 w = rz * ry * rx * p.cast<double>() + Vec3(10, -5, 2);
    EXPECT_LT(nearest(r.cloud, w.cast<float>()), 1e-4) << "sensor point " << p.transpose();
  }
  // A pure translation and a pure rotation, each on its own.
  CloudPipeline p2(plainConfig());
  EXPECT_LT(nearest(p2.process(cloudOf({{1, 0, 0}}), makePose(Vec3(0, 0, 5), 0, 0, 0)).cloud, {1, 0, 5}),
            1e-5);
  EXPECT_LT(
      nearest(p2.process(cloudOf({{1, 0, 0}}), makePose(Vec3::Zero(), 0, 0, M_PI / 2)).cloud, {0, 1, 0}),
      1e-5);
  EXPECT_LT(
      nearest(p2.process(cloudOf({{1, 0, 0}}), makePose(Vec3::Zero(), 0, M_PI / 2, 0)).cloud, {0, 0, -1}),
      1e-5);
}

TEST(CloudPipeline, CropsToSphereAroundVehicle) {
  PipelineConfig c = plainConfig();
  c.obs_avoid_distance_m = 5.0;
  c.merge_margin_m = 0.0;
  c.resolution_m = 0.05;
  CloudPipeline pipeline(c);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 1; i <= 10; ++i)
    for (const Eigen::Vector3f& dir : {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, -1, 0),
                                       Eigen::Vector3f(0.6f, 0, 0.8f), Eigen::Vector3f(-0.6f, 0.8f, 0)})
      pts.push_back(dir * (i - 0.01f));  // 0.99 .. 9.99 m
  // Centre = the sensor: 5 distances of each direction are inside.
  PipelineResult r = pipeline.process(cloudOf(pts), makePose(Vec3(1, 1, 1), 0, 0, 0));
  EXPECT_EQ(r.cloud.points.size(), 20u);
  for (const auto& p : r.cloud.points) EXPECT_LE((p - Eigen::Vector3f(1, 1, 1)).norm(), 5.0 + 1e-4);
  // Centre given explicitly (the vehicle, 3 m ahead of the sensor along x).
  pipeline.reset();
  r = pipeline.process(cloudOf(pts), makePose(Vec3::Zero(), 0, 0, 0), Vec3(3, 0, 0));
  std::size_t expected = 0;
  for (const auto& p : pts) expected += (p - Eigen::Vector3f(3, 0, 0)).norm() <= 5.0f;
  EXPECT_EQ(r.cloud.points.size(), expected);
  for (const auto& p : r.cloud.points) EXPECT_LE((p - Eigen::Vector3f(3, 0, 0)).norm(), 5.0 + 1e-4);
  EXPECT_LT(nearest(r.cloud, {7.99f, 0, 0}), 1e-4);  // 8 m from the sensor, 5 from the vehicle
}

TEST(CloudPipeline, DropsSelfHitsByRangeFromSensor) {
  PipelineConfig c = plainConfig();
  c.min_range_m = 0.5;
  CloudPipeline pipeline(c);
  const std::vector<Eigen::Vector3f> pts = {
      {0.1f, 0, 0}, {0, 0.3f, 0.3f}, {0, 0, -0.49f}, {0.6f, 0, 0}, {2, 1, 0}};
  // The crop centre is elsewhere: min range is measured from the sensor, not the vehicle.
  const PipelineResult r = pipeline.process(cloudOf(pts), makePose(Vec3(0, 0, 1), 0, 0, 0), Vec3(1, 1, 1));
  EXPECT_EQ(r.min_range_dropped, 3u);
  EXPECT_EQ(r.cloud.points.size(), 2u);
  EXPECT_LT(nearest(r.cloud, {0.6f, 0, 1}), 1e-5);
  EXPECT_LT(nearest(r.cloud, {2, 1, 1}), 1e-5);
}

class VoxelFilterTest : public ::testing::TestWithParam<VoxelFilter> {};

TEST_P(VoxelFilterTest, OnePointPerVoxelAtTheCentroid) {
  PipelineConfig c = plainConfig();
  c.resolution_m = 0.2;
  c.voxel_filter = GetParam();
  CloudPipeline pipeline(c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.3f, 1.7f);
  std::vector<Eigen::Vector3f> pts(20000);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng)};
  const PipelineResult r = pipeline.process(cloudOf(pts), Pose{});

  std::map<VoxelKey, std::pair<Eigen::Vector3d, int>> truth;  // sum, count
  for (const auto& p : pts) {
    auto& [sum, n] = truth.try_emplace(voxelOf(p, 0.2f), Eigen::Vector3d::Zero(), 0).first->second;
    sum += p.cast<double>();
    ++n;
  }
  ASSERT_EQ(r.cloud.points.size(), truth.size());
  std::set<VoxelKey> seen;
  for (const auto& q : r.cloud.points) {
    const VoxelKey key = voxelOf(q, 0.2f);
    EXPECT_TRUE(seen.insert(key).second) << "two points in one voxel";
    auto it = truth.find(key);
    ASSERT_NE(it, truth.end()) << "centroid outside every occupied voxel: " << q.transpose();
    const Eigen::Vector3d mean = it->second.first / it->second.second;
    EXPECT_LT((q.cast<double>() - mean).norm(), 1e-4);
  }
}

INSTANTIATE_TEST_SUITE_P(Filters, VoxelFilterTest, ::testing::Values(VoxelFilter::Dense, VoxelFilter::Pcl),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(CloudPipeline, DenseVoxelFilterMatchesPclVoxelGrid) {
  // A lidar-like cloud through the whole pipeline with each filter: the same voxel centroids.
  const Pose sensor = makePose(Vec3(0.3, -0.2, 1.0), 0.05, 0.0, 0.7);
  const auto scan = mavplan::test::scanScene(scene(), sensor);
  PipelineConfig c;
  c.merge_scans = 1;
  c.obs_avoid_distance_m = 12.0;
  c.ground = GroundRemoval::None;
  c.voxel_filter = VoxelFilter::Dense;
  const PipelineResult dense = CloudPipeline(c).process(scan.sensor_frame, sensor);
  c.voxel_filter = VoxelFilter::Pcl;
  const PipelineResult pcl = CloudPipeline(c).process(scan.sensor_frame, sensor);
  ASSERT_GT(dense.cloud.points.size(), 1000u);
  ASSERT_EQ(dense.cloud.points.size(), pcl.cloud.points.size());
  std::map<VoxelKey, Eigen::Vector3f> by_voxel;
  for (const auto& p : pcl.cloud.points) by_voxel[voxelOf(p, 0.2f)] = p;
  std::size_t matched = 0;
  for (const auto& p : dense.cloud.points) {
    auto it = by_voxel.find(voxelOf(p, 0.2f));
    if (it != by_voxel.end() && (it->second - p).norm() < 1e-5f) ++matched;
  }
  EXPECT_EQ(matched, dense.cloud.points.size());
}

TEST(CloudPipeline, FusedCropAndDownsampleMatchesPclOnMergedScans) {
  // The dense filter crops and downsamples in one pass over the merge buffer (sphere_voxels):
  // over five scans from a moving, turning sensor with three merged, the same voxels and
  // centroids as cropping into a cloud and running pcl::VoxelGrid on it.
  PipelineConfig c;
  c.merge_scans = 3;
  c.obs_avoid_distance_m = 5.0;
  c.ground = GroundRemoval::None;
  c.voxel_filter = VoxelFilter::Dense;
  CloudPipeline fused(c);
  c.voxel_filter = VoxelFilter::Pcl;
  CloudPipeline reference(c);
  for (int k = 0; k < 5; ++k) {
    const Pose sensor = makePose(Vec3(0.3 + 0.4 * k, -0.2 + 0.1 * k, 1.0), 0.05, 0.02 * k, 0.7 + 0.2 * k);
    const auto scan = mavplan::test::scanScene(scene(), sensor);
    const PipelineResult a = fused.process(scan.sensor_frame, sensor);
    const PipelineResult b = reference.process(scan.sensor_frame, sensor);
    EXPECT_EQ(a.merged_points, b.merged_points) << "scan " << k;
    ASSERT_GT(a.cloud.points.size(), 100u) << "scan " << k;
    ASSERT_EQ(a.cloud.points.size(), b.cloud.points.size()) << "scan " << k;
    std::map<VoxelKey, Eigen::Vector3f> by_voxel;
    for (const auto& p : b.cloud.points) by_voxel[voxelOf(p, 0.2f)] = p;
    std::size_t matched = 0;
    for (const auto& p : a.cloud.points) {
      auto it = by_voxel.find(voxelOf(p, 0.2f));
      if (it != by_voxel.end() && (it->second - p).norm() < 1e-5f) ++matched;
    }
    EXPECT_EQ(matched, a.cloud.points.size()) << "scan " << k;
  }
}

TEST(CloudPipeline, VoxelGridWithTooManyVoxelsForPclsIntIndex) {
  // 2000 m across at 0.1 m: 8e12 voxels, far beyond PCL's int index. The pipeline splits the
  // cloud into slabs instead of letting PCL return it unfiltered.
  PipelineConfig c = plainConfig();
  c.obs_avoid_distance_m = 1000.0;
  c.resolution_m = 0.1;
  CloudPipeline pipeline(c);
  std::vector<Eigen::Vector3f> pts;
  const std::vector<Eigen::Vector3f> centres = {{-990.05f, 0.05f, 0.05f},
                                                {990.05f, 0.05f, 0.05f},
                                                {0.05f, 990.05f, 0.05f},
                                                {0.05f, 0.05f, -990.05f},
                                                {300.05f, -500.05f, 0.05f}};
  for (const auto& centre : centres)
    for (float d : {-0.02f, 0.0f, 0.02f}) pts.push_back(centre + Eigen::Vector3f(d, -d, d));
  const PipelineResult r = pipeline.process(cloudOf(pts), Pose{});
  ASSERT_EQ(r.cloud.points.size(), centres.size());
  for (const auto& centre : centres) EXPECT_LT(nearest(r.cloud, centre), 1e-3) << centre.transpose();
}

TEST(CloudPipeline, DropsAndCountsNonFinitePoints) {
  CloudPipeline pipeline(plainConfig());
  const std::vector<Eigen::Vector3f> pts = {{1, 1, 1},           {kNaN, 0, 0}, {0, kInf, 0},
                                            {0, 0, -kInf},       {2, 2, 2},    {kNaN, kNaN, kNaN},
                                            {kInf, -kInf, kNaN}, {3, -1, 0.5f}};
  const PipelineResult r = pipeline.process(cloudOf(pts), makePose(Vec3(1, 2, 3), 0, 0, 0.5));
  EXPECT_EQ(r.input_points, pts.size());
  EXPECT_EQ(r.nonfinite_dropped, 5u);
  EXPECT_EQ(r.cloud.points.size(), 3u);
  for (const auto& p : r.cloud.points) EXPECT_TRUE(p.allFinite());
}

TEST(CloudPipeline, EmptyAndAllNaNClouds) {
  PipelineConfig c = plainConfig();
  c.merge_scans = 2;
  for (GroundRemoval g :
       {GroundRemoval::None, GroundRemoval::Height, GroundRemoval::Ransac, GroundRemoval::RangeImage}) {
    c.ground = g;
    c.outlier_removal = true;
    CloudPipeline pipeline(c);
    PipelineResult r = pipeline.process(PointCloud{}, Pose{});
    EXPECT_TRUE(r.cloud.points.empty()) << toString(g);
    EXPECT_EQ(r.input_points, 0u);
    std::vector<Eigen::Vector3f> nan(1000, Eigen::Vector3f(kNaN, kNaN, kNaN));
    for (std::size_t i = 0; i < nan.size(); i += 3) nan[i] = Eigen::Vector3f(1, kInf, 2);
    r = pipeline.process(cloudOf(nan), Pose{});
    EXPECT_TRUE(r.cloud.points.empty()) << toString(g);
    EXPECT_EQ(r.nonfinite_dropped, 1000u);
    EXPECT_EQ(r.ground_removed, 0u);
  }
}

TEST(CloudPipeline, MergeBufferKeepsExactlyTheLastNScans) {
  PipelineConfig c = plainConfig();
  c.merge_scans = 3;
  CloudPipeline pipeline(c);
  PipelineResult r;
  for (int k = 1; k <= 5; ++k) {
    r = pipeline.process(cloudOf({{static_cast<float>(k), 0, 0}}), Pose{});
    EXPECT_EQ(pipeline.bufferedScans(), static_cast<std::size_t>(std::min(k, 3)));
    EXPECT_EQ(r.cloud.points.size(), static_cast<std::size_t>(std::min(k, 3)));
  }
  for (float x : {3.f, 4.f, 5.f}) EXPECT_LT(nearest(r.cloud, {x, 0, 0}), 1e-5) << x;
  for (float x : {1.f, 2.f}) EXPECT_GT(nearest(r.cloud, {x, 0, 0}), 0.5) << x;
  // An empty scan is a scan too: it pushes the oldest out.
  r = pipeline.process(PointCloud{}, Pose{});
  EXPECT_EQ(r.cloud.points.size(), 2u);
  pipeline.reset();
  EXPECT_EQ(pipeline.bufferedScans(), 0u);
  r = pipeline.process(cloudOf({{7, 0, 0}}), Pose{});
  ASSERT_EQ(r.cloud.points.size(), 1u);
  EXPECT_LT(nearest(r.cloud, {7, 0, 0}), 1e-5);
}

TEST(CloudPipeline, MergedScansAreCroppedAroundTheCurrentPose) {
  PipelineConfig c = plainConfig();
  c.merge_scans = 3;
  c.obs_avoid_distance_m = 5.0;
  c.merge_margin_m = 10.0;
  CloudPipeline pipeline(c);
  pipeline.process(cloudOf({{4, 0, 0}}), Pose{});  // world (4, 0, 0)
  // Sensor moved to x = -3: the old point is 7 m away now, this scan's point 2 m.
  const PipelineResult r = pipeline.process(cloudOf({{2, 0, 0}}), makePose(Vec3(-3, 0, 0), 0, 0, M_PI));
  ASSERT_EQ(r.cloud.points.size(), 1u);
  EXPECT_LT(nearest(r.cloud, {-5, 0, 0}), 1e-5);
  // Back at the origin, both are inside again (the buffer kept the first one).
  const PipelineResult back = pipeline.process(PointCloud{}, Pose{});
  EXPECT_EQ(back.cloud.points.size(), 2u);
}

// --- ground removal on a synthetic 16-ring scan --------------------------------------------

namespace {

struct GroundCase {
  GroundRemoval method;
  double roll_rad;  // a tilted vehicle: the slopes must be measured level, not in the sensor frame
};

class GroundRemovalTest : public ::testing::TestWithParam<GroundCase> {};

// Flat ground at z = -0.1 (so ground voxel centroids are at -0.1, inside their own voxel
// layer), a 0.1 m pole 3 m ahead, a 1.6 m box 4.5 m to the left and a wall 8 m behind.
LidarScene scene() {
  LidarScene s;
  s.ground_z = -0.1;
  s.poles.push_back({Vec3(3, 0.05, -0.1), 0.1, 2.1});
  s.boxes.push_back({Vec3(-0.5, 4.5, -0.1), Vec3(0.5, 5.5, 1.5)});
  s.boxes.push_back({Vec3(-8.3, -6, -0.1), Vec3(-8, 6, 3)});
  return s;
}

struct Census {
  std::size_t ground = 0, pole = 0, box = 0, wall = 0;
};

Census census(const PointCloud& cloud) {
  Census n;
  for (const auto& p : cloud.points) {
    if (std::abs(p.z() + 0.1f) < 0.02f) {
      ++n.ground;
      continue;
    }
    // Obstacles are scored above the ground's voxel layer [-0.2, 0): their lowest 0.1 m shares
    // voxels with the ground, and a height or plane threshold cannot tell those apart.
    if (p.z() < 0.0f) continue;
    if (std::hypot(p.x() - 3.0f, p.y() - 0.05f) < 0.35f) ++n.pole;
    if (p.x() > -0.7f && p.x() < 0.7f && p.y() > 4.3f && p.y() < 5.7f) ++n.box;
    if (p.x() > -8.5f && p.x() < -7.8f) ++n.wall;
  }
  return n;
}

}  // namespace

TEST_P(GroundRemovalTest, RemovesGroundKeepsObstaclesOnIt) {
  const GroundCase gc = GetParam();
  const Pose sensor = makePose(Vec3(0, 0, 1.0), gc.roll_rad, 0.0, 0.3);
  const auto scan = mavplan::test::scanScene(scene(), sensor);
  // Sanity of the synthetic scene: every object is seen.
  std::map<int, int> hits;
  for (int h : scan.hit) ++hits[h];
  ASSERT_GT(hits[LidarScene::kGround], 5000);
  ASSERT_GT(hits[LidarScene::kPole], 30);
  ASSERT_GT(hits[LidarScene::kBox], 500);

  PipelineConfig c;
  c.merge_scans = 1;
  c.obs_avoid_distance_m = 12.0;
  c.ground = GroundRemoval::None;
  c.ground_height_m = 0.0;  // height method: ground is at -0.1, the pole's lowest return at ~0.2
  const Census before = census(CloudPipeline(c).process(scan.sensor_frame, sensor).cloud);
  ASSERT_GT(before.ground, 1000u);
  ASSERT_GT(before.pole, 10u);
  ASSERT_GT(before.box, 20u);
  ASSERT_GT(before.wall, 100u);

  c.ground = gc.method;
  const PipelineResult r = CloudPipeline(c).process(scan.sensor_frame, sensor);
  const Census after = census(r.cloud);
  std::printf(
      "%s roll %.2f: voxels before -> after: ground %zu -> %zu, pole %zu -> %zu, box %zu -> %zu, wall %zu -> "
      "%zu\n",
      toString(gc.method), gc.roll_rad, before.ground, after.ground, before.pole, after.pole, before.box,
      after.box, before.wall, after.wall);
  EXPECT_GT(r.ground_removed, 0u);
  EXPECT_LE(after.ground, before.ground / 20) << "at least 95% of the ground voxels go";
  EXPECT_GE(after.pole * 10, before.pole * 9) << "at least 90% of the pole stays";
  EXPECT_GE(after.box * 10, before.box * 9);
  EXPECT_GE(after.wall * 10, before.wall * 9) << "a wall is not ground";
}

INSTANTIATE_TEST_SUITE_P(
    Methods, GroundRemovalTest,
    ::testing::Values(GroundCase{GroundRemoval::Height, 0.0}, GroundCase{GroundRemoval::Ransac, 0.0},
                      GroundCase{GroundRemoval::Ransac, 0.2}, GroundCase{GroundRemoval::RangeImage, 0.0},
                      GroundCase{GroundRemoval::RangeImage, 0.2}),
    [](const auto& info) {
      return std::string(toString(info.param.method)) + (info.param.roll_rad != 0.0 ? "_tilted" : "");
    });

TEST(CloudPipeline, RangeImageGroundIsCountedInRawPoints) {
  const Pose sensor = makePose(Vec3(0, 0, 1.0), 0, 0, 0);
  const auto scan = mavplan::test::scanScene(scene(), sensor);
  std::size_t ground_hits = 0;
  for (int h : scan.hit) ground_hits += h == LidarScene::kGround;
  PipelineConfig c;
  c.ground = GroundRemoval::RangeImage;
  c.min_range_m = 0.0;
  const PipelineResult r = CloudPipeline(c).process(scan.sensor_frame, sensor);
  // Labelled on the whole scan (before the crop): nearly every ground return, few others.
  EXPECT_GE(r.ground_removed * 100, ground_hits * 95);
  EXPECT_LE(r.ground_removed, ground_hits + (scan.hit.size() - ground_hits) / 20);
}

TEST(CloudPipeline, NoGroundRemovalWithoutGround) {
  // A scan with no ground at all (only the wall): range_image and ransac must keep it.
  LidarScene s;
  s.ground_z = -1e9;
  s.boxes.push_back({Vec3(-8.3, -6, -3), Vec3(-8, 6, 3)});
  const Pose sensor = makePose(Vec3(0, 0, 1.0), 0, 0, 0);
  const auto scan = mavplan::test::scanScene(s, sensor);
  ASSERT_GT(scan.hit.size(), 1000u);
  PipelineConfig c;
  c.obs_avoid_distance_m = 12.0;
  c.ground = GroundRemoval::None;
  const std::size_t all = CloudPipeline(c).process(scan.sensor_frame, sensor).cloud.points.size();
  for (GroundRemoval g : {GroundRemoval::Ransac, GroundRemoval::RangeImage}) {
    c.ground = g;
    const PipelineResult r = CloudPipeline(c).process(scan.sensor_frame, sensor);
    EXPECT_GE(r.cloud.points.size() * 100, all * 95) << toString(g);
  }
}

TEST(CloudPipeline, StatisticalOutliersRemoved) {
  PipelineConfig c = plainConfig();
  c.resolution_m = 0.05;
  c.outlier_removal = true;
  c.outlier_neighbours = 8;
  c.outlier_stddev = 1.0;
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20; ++i)  // a dense 1 m x 1 m patch
    for (int j = 0; j < 20; ++j) pts.emplace_back(2 + i * 0.05f, j * 0.05f, 0);
  const std::vector<Eigen::Vector3f> strays = {{-10, 5, 3}, {8, -9, 4}, {0, 0, 12}};
  pts.insert(pts.end(), strays.begin(), strays.end());
  const PipelineResult r = CloudPipeline(c).process(cloudOf(pts), Pose{});
  EXPECT_GE(r.outliers_removed, strays.size());
  for (const auto& s : strays) EXPECT_GT(nearest(r.cloud, s), 1.0);
  EXPECT_GE(r.cloud.points.size(), 380u);  // the patch (at most its rim may go)
  EXPECT_EQ(r.cloud.points.size() + r.outliers_removed, pts.size());
}

TEST(CloudPipeline, TwoMillionPointsWithinBoundedMemory) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-15.f, 15.f);
  PointCloud big;
  big.points.resize(2'000'000);
  for (auto& p : big.points) p = {u(rng), u(rng), u(rng)};
  for (std::size_t i = 0; i < big.points.size(); i += 1000) big.points[i].x() = kNaN;
  const Pose pose = makePose(Vec3(100, 50, 3), 0.05, -0.02, 2.0);
  for (GroundRemoval g : {GroundRemoval::Height, GroundRemoval::RangeImage}) {
    PipelineConfig c;  // the paper's setting: 5 m, 0.2 m, 3 scans
    c.ground = g;
    c.ground_height_m = -1e3;  // keep everything: check the voxel count bound
    c.outlier_removal = true;
    CloudPipeline pipeline(c);
    for (int k = 0; k < 3; ++k) {  // fill the merge buffer
      const PipelineResult r = pipeline.process(big, pose);
      EXPECT_EQ(r.input_points, 2'000'000u);
      EXPECT_EQ(r.nonfinite_dropped, 2000u);
      ASSERT_FALSE(r.cloud.points.empty());
      // A 5 m sphere holds at most (50 + 1)^3 voxels of 0.2 m; every centroid is inside it.
      EXPECT_LE(r.cloud.points.size(), 51u * 51u * 51u);
      std::set<VoxelKey> voxels;
      for (const auto& p : r.cloud.points) {
        ASSERT_TRUE(p.allFinite());
        ASSERT_LE((p.cast<double>() - pose.position).norm(), 5.0 + 1e-3);
        voxels.insert(voxelOf(p, 0.2f));
      }
      // One point per voxel; a float centroid of points hugging a voxel face can round onto
      // the face and recompute into the neighbour (about 1 in 20,000 here), so allow a few.
      EXPECT_LE(r.cloud.points.size() - voxels.size(), r.cloud.points.size() / 2000 + 1);
      EXPECT_GT(r.merged_points, r.cloud.points.size());
    }
  }
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  // Peak memory of the whole test process: the 24 MB input, three buffered scans cropped to
  // 7 m and the PCL clouds; nothing quadratic, no copy per stage.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  EXPECT_LT(usage.ru_maxrss / 1024, 700) << "peak RSS in MB";
#endif
}

TEST(CloudPipeline, RealOctomapScan) {
  // liboctomap's real 88,206-point laser scan (sensor at the origin), seen from a moved and
  // rotated sensor: the pipeline's voxels are exactly the voxels of the raw points in the 5 m
  // sphere, computed here independently.
  const char* path = "/usr/share/doc/liboctomap-dev/examples/data/scan.dat.bz2";
  if (!std::ifstream(path)) GTEST_SKIP() << path << " missing (liboctomap-dev)";
  const std::vector<Scan> scans = readScanDat(path);
  ASSERT_EQ(scans.size(), 1u);
  const PointCloud& world = scans[0].cloud;
  const Pose sensor = makePose(Vec3(0.4, -0.2, 0.1), 0.02, -0.03, 0.8);
  const Eigen::Matrix3d rt = sensor.orientation.toRotationMatrix().transpose();
  PointCloud in_sensor;
  for (const auto& w : world.points)
    in_sensor.points.push_back((rt * (w.cast<double>() - sensor.position)).cast<float>());

  PipelineConfig c;  // the paper's 5 m, 0.2 m; nothing removed but self hits
  c.merge_scans = 1;
  c.ground = GroundRemoval::None;
  const PipelineResult r = CloudPipeline(c).process(in_sensor, sensor);
  EXPECT_EQ(r.input_points, 88206u);
  std::set<VoxelKey> expected;
  for (const auto& w : world.points) {
    const double d_sensor = (w.cast<double>() - sensor.position).norm();
    if (d_sensor >= 0.5 && d_sensor <= 5.0) expected.insert(voxelOf(w, 0.2f));
  }
  ASSERT_GT(expected.size(), 500u);
  std::set<VoxelKey> got;
  for (const auto& p : r.cloud.points) got.insert(voxelOf(p, 0.2f));
  // Rounding (the round trip to the sensor frame, float centroids on a voxel face) may move a
  // handful of points across a voxel face.
  std::size_t common = 0;
  for (const auto& k : got) common += expected.count(k);
  std::printf("real scan: %zu voxels expected, %zu produced, %zu in common\n", expected.size(), got.size(),
              common);
  EXPECT_GE(common * 100, expected.size() * 99);
  EXPECT_LE(r.cloud.points.size(), expected.size() + expected.size() / 100);
}

// --- YAML ------------------------------------------------------------------------------------

namespace {

ConfigNode perceptionNode(const std::string& text) {
  return ConfigNode::parse(text, "perception.yaml").required("perception");
}

}  // namespace

TEST(PipelineConfigYaml, ReadsEveryKey) {
  const PipelineConfig c = readPipelineConfig(perceptionNode(
      "perception:\n"
      "  merge_scans: 4\n"
      "  obs_avoid_distance_m: 6.5\n"
      "  min_range_m: 0.4\n"
      "  resolution_m: 0.1\n"
      "  merge_margin_m: 1.5\n"
      "  voxel_filter: pcl\n"
      "  ground: {method: range_image, max_slope_deg: 12, max_step_m: 0.25}\n"
      "  outliers: {enabled: true, neighbours: 10, stddev: 2.0}\n"
      "  lidar: {rings: 32, min_elevation_deg: -30, max_elevation_deg: 10, azimuth_resolution_deg: 0.4}\n"));
  EXPECT_EQ(c.merge_scans, 4u);
  EXPECT_DOUBLE_EQ(c.obs_avoid_distance_m, 6.5);
  EXPECT_DOUBLE_EQ(c.min_range_m, 0.4);
  EXPECT_DOUBLE_EQ(c.resolution_m, 0.1);
  EXPECT_DOUBLE_EQ(c.merge_margin_m, 1.5);
  EXPECT_EQ(c.voxel_filter, VoxelFilter::Pcl);
  EXPECT_EQ(c.ground, GroundRemoval::RangeImage);
  EXPECT_DOUBLE_EQ(c.range_max_slope_deg, 12);
  EXPECT_DOUBLE_EQ(c.range_max_step_m, 0.25);
  EXPECT_TRUE(c.outlier_removal);
  EXPECT_EQ(c.outlier_neighbours, 10);
  EXPECT_DOUBLE_EQ(c.outlier_stddev, 2.0);
  EXPECT_EQ(c.lidar.rings, 32);
  EXPECT_DOUBLE_EQ(c.lidar.min_elevation_deg, -30);
  EXPECT_DOUBLE_EQ(c.lidar.max_elevation_deg, 10);
  EXPECT_DOUBLE_EQ(c.lidar.azimuth_resolution_deg, 0.4);

  const PipelineConfig r = readPipelineConfig(perceptionNode(
      "perception:\n  ground: {method: ransac, distance_m: 0.1, max_tilt_deg: 20, max_iterations: 50, "
      "min_inliers: 10}\n"));
  EXPECT_EQ(r.ground, GroundRemoval::Ransac);
  EXPECT_DOUBLE_EQ(r.ransac_distance_m, 0.1);
  EXPECT_DOUBLE_EQ(r.ransac_max_tilt_deg, 20);
  EXPECT_EQ(r.ransac_max_iterations, 50);
  EXPECT_EQ(r.ransac_min_inliers, 10);
  EXPECT_EQ(readPipelineConfig(perceptionNode("perception:\n  ground: {method: none}\n")).ground,
            GroundRemoval::None);
  EXPECT_DOUBLE_EQ(
      readPipelineConfig(perceptionNode("perception:\n  ground: {method: height, height_m: -0.5}\n"))
          .ground_height_m,
      -0.5);
  // Empty map: all defaults.
  const PipelineConfig d = readPipelineConfig(perceptionNode("perception: {}\n"));
  EXPECT_EQ(d.merge_scans, 3u);
  EXPECT_DOUBLE_EQ(d.resolution_m, 0.2);
  EXPECT_EQ(d.ground, GroundRemoval::Height);
  EXPECT_EQ(d.voxel_filter, VoxelFilter::Dense);
}

TEST(PipelineConfigYaml, ErrorsNameFileLineAndKey) {
  using mavplan::test::messageOf;
  auto error = [](const std::string& text) {
    return messageOf<ConfigError>([&] { readPipelineConfig(perceptionNode(text)); });
  };
  std::string m = error("perception:\n  merge_scans: 2\n  resolutoin_m: 0.2\n");
  EXPECT_NE(m.find("perception.yaml:3:"), std::string::npos) << m;
  EXPECT_NE(m.find("resolutoin_m"), std::string::npos) << m;
  EXPECT_NE(m.find("resolution_m"), std::string::npos) << m;  // lists the accepted keys

  m = error("perception:\n  resolution_m: -0.2\n");
  EXPECT_NE(m.find("perception.yaml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("resolution_m"), std::string::npos) << m;

  m = error("perception:\n  ground: {method: lidar_magic}\n");
  EXPECT_NE(m.find("perception.yaml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("range_image"), std::string::npos) << m;

  m = error("perception:\n  ground:\n    method: height\n    max_slope_deg: 10\n");  // a range_image key
  EXPECT_NE(m.find("perception.yaml:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("max_slope_deg"), std::string::npos) << m;

  m = error("perception:\n  merge_scans: 0\n");
  EXPECT_NE(m.find("perception.yaml:2:"), std::string::npos) << m;
  m = error("perception:\n  outliers: {enabled: yes please}\n");
  EXPECT_NE(m.find("perception.yaml:2:"), std::string::npos) << m;
  m = error("perception:\n  lidar: {min_elevation_deg: 10, max_elevation_deg: -10}\n");
  EXPECT_NE(m.find("perception.yaml:2:"), std::string::npos) << m;
  m = error("perception:\n  obs_avoid_distance_m: 1.0\n  min_range_m: 2.0\n");
  EXPECT_NE(m.find("perception.yaml:3:"), std::string::npos) << m;
  EXPECT_NE(m.find("min_range_m"), std::string::npos) << m;
}

TEST(PipelineConfigYaml, ExampleConfigLoads) {
  const ConfigNode root = ConfigNode::loadFile(std::string(MAVPLAN_SOURCE_DIR) + "/config/perception.yaml");
  const PipelineConfig c = readPipelineConfig(root.required("perception"));
  EXPECT_NO_THROW(CloudPipeline{c});
}

TEST(CloudPipeline, RejectsBadConfigAndPose) {
  PipelineConfig c;
  c.resolution_m = -0.2;
  std::string m = mavplan::test::messageOf<ConfigError>([&] { CloudPipeline{c}; });
  EXPECT_NE(m.find("resolution_m"), std::string::npos) << m;
  c = PipelineConfig{};
  c.merge_scans = 0;
  m = mavplan::test::messageOf<ConfigError>([&] { CloudPipeline{c}; });
  EXPECT_NE(m.find("merge_scans"), std::string::npos) << m;

  CloudPipeline pipeline{PipelineConfig{}};
  Pose bad;
  bad.position.x() = std::nan("");
  m = mavplan::test::messageOf<mavplan::Error>([&] { pipeline.process(cloudOf({{1, 1, 1}}), bad); });
  EXPECT_NE(m.find("not finite"), std::string::npos) << m;
  m = mavplan::test::messageOf<mavplan::Error>([&] {
    pipeline.process(cloudOf({{1, 1, 1}}), Pose{}, Vec3(0, kInf, 0));
  });
  EXPECT_NE(m.find("not finite"), std::string::npos) << m;
  m = mavplan::test::messageOf<mavplan::Error>([&] {
    pipeline.process(cloudOf({{1, 1, 1}}), makePose(Vec3(0, 0, 1e9), 0, 0, 0));
  });
  EXPECT_NE(m.find("1e6 m"), std::string::npos) << m;
  bad = Pose{};
  bad.orientation.coeffs().setZero();
  m = mavplan::test::messageOf<mavplan::Error>([&] { pipeline.process(cloudOf({{1, 1, 1}}), bad); });
  EXPECT_NE(m.find("quaternion"), std::string::npos) << m;
}

TEST(CloudPipeline, TimingsAreReported) {
  const Pose sensor = makePose(Vec3(0, 0, 1.0), 0, 0, 0);
  const auto scan = mavplan::test::scanScene(scene(), sensor);
  PipelineConfig c;
  c.ground = GroundRemoval::RangeImage;
  c.outlier_removal = true;
  const PipelineResult r = CloudPipeline(c).process(scan.sensor_frame, sensor);
  const StageTimings& t = r.timings;
  for (double v : {t.transform_ms, t.merge_ms, t.crop_ms, t.downsample_ms, t.ground_ms, t.outlier_ms})
    EXPECT_GE(v, 0.0);
  EXPECT_GT(t.total_ms, 0.0);
  EXPECT_GE(t.total_ms + 1e-6,
            t.transform_ms + t.merge_ms + t.crop_ms + t.downsample_ms + t.ground_ms + t.outlier_ms - 1e-3);
}
