// One conformance suite for every map backend (plugins of kind `map`), each loaded through the
// plugin catalog: the same clouds in give the same answers out, within one voxel. A new backend
// is correct when it passes. The reference is FclWorld (FCL) over the voxels of the same cloud.
#include <mavplan/map.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/world.hpp>

#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

#include "test_helpers.hpp"

using namespace mavplan;

namespace {

const PluginCatalog& catalog() {
  static const PluginCatalog c(PluginCatalog::searchPath());
  return c;
}

constexpr double kRes = 0.2;  // every backend's default resolution_m
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// A wall of voxel centres: x in voxel [2.0, 2.2), y in [-2, 2], z in [-1, 1].
PointCloud wall(double x = 2.1) {
  PointCloud c;
  for (double y = -1.9; y < 2.0; y += kRes)
    for (double z = -0.9; z < 1.0; z += kRes) c.points.emplace_back(x, y, z);
  return c;
}

std::vector<Vec3> toVec3(const PointCloud& c) {
  std::vector<Vec3> out;
  for (const auto& p : c.points) out.push_back(p.cast<double>());
  return out;
}

class MapConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const PluginEntry& entry = catalog().find(PluginKind::Map, GetParam());
    map_ = makeMap(entry, defaultParamValues(entry.cls->params));
    ASSERT_TRUE(map_);
  }
  ObstacleQueryPtr insertWall() {
    map_->insert(wall(), Pose());
    return map_->snapshot();
  }
  std::shared_ptr<ObstacleMap> map_;  // declared before any snapshot a test keeps: outlives them
};

TEST_P(MapConformance, EmptyMapIsAllFree) {
  const ObstacleQueryPtr q = map_->snapshot();
  ASSERT_TRUE(q);
  EXPECT_DOUBLE_EQ(q->resolution_m(), kRes);
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(2.1, 0, 0), Vec3(-50, 3, 7)}) {
    EXPECT_TRUE(q->isFree(p, RobotBody::sphere(0.3)));
    EXPECT_TRUE(q->isFree(p, RobotBody::box(Vec3(0.6, 0.4, 0.2))));
    EXPECT_FALSE(q->nearestObstacle(p).has_value());
    EXPECT_TRUE(q->obstaclesWithin(p, 3.0).empty());
    EXPECT_EQ(q->clearance(p, RobotBody::sphere(0.3)), std::numeric_limits<double>::infinity());
  }
  EXPECT_TRUE(q->isSegmentFree(Vec3(0, 0, 0), Vec3(4, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_TRUE(q->isSegmentFree(Vec3(0, 0, 0), Vec3(4, 1, 0), RobotBody::box(Vec3(0.6, 0.6, 0.6))));
}

TEST_P(MapConformance, IsFreeNearAndFarFromAWall) {
  const ObstacleQueryPtr q = insertWall();
  const RobotBody sphere = RobotBody::sphere(0.3), box = RobotBody::box(Vec3(0.6, 0.6, 0.6));
  // The wall face is at x = 2.0: 0.2 m from (1.8, 0, 0), 0.5 m from (1.5, 0, 0).
  EXPECT_FALSE(q->isFree(Vec3(2.1, 0, 0), sphere));
  EXPECT_FALSE(q->isFree(Vec3(1.8, 0, 0), sphere));
  EXPECT_TRUE(q->isFree(Vec3(1.5, 0, 0), sphere));
  EXPECT_TRUE(q->isFree(Vec3(0.5, 0, 0), sphere));
  EXPECT_FALSE(q->isFree(Vec3(1.8, 0, 0), box));
  EXPECT_TRUE(q->isFree(Vec3(1.5, 0, 0), box));
  // Beside the wall's end (y = 2.0): the box reaches 0.1 m past it, the sphere stays 0.2 m off.
  EXPECT_FALSE(q->isFree(Vec3(2.1, 2.2, 0), box));
  EXPECT_TRUE(q->isFree(Vec3(2.1, 2.5, 0), sphere));
  EXPECT_FALSE(q->isFree(Vec3(kNaN, 0, 0), sphere));  // NaN is never free
}

TEST_P(MapConformance, SegmentThroughTheWallIsBlockedBesideItIsFree) {
  const ObstacleQueryPtr q = insertWall();
  for (const RobotBody& body : {RobotBody::sphere(0.2), RobotBody::box(Vec3(0.4, 0.4, 0.4))}) {
    // Both endpoints are free; only the swept volume finds the 0.2 m wall in between.
    ASSERT_TRUE(q->isFree(Vec3(1.0, 0, 0), body));
    ASSERT_TRUE(q->isFree(Vec3(3.5, 0.5, 0), body));
    EXPECT_FALSE(q->isSegmentFree(Vec3(1.0, 0, 0), Vec3(3.5, 0.5, 0), body));
    EXPECT_TRUE(q->isSegmentFree(Vec3(1.0, 2.7, 0), Vec3(3.5, 2.7, 0), body));
    EXPECT_TRUE(q->isSegmentFree(Vec3(1.0, -1, 0), Vec3(1.5, 1, 0.5), body));
  }
}

TEST_P(MapConformance, NearestObstacleWithinOneVoxelOfTheTruth) {
  const ObstacleQueryPtr q = insertWall();
  const auto n = q->nearestObstacle(Vec3(0.5, 0.3, 0.1));
  ASSERT_TRUE(n.has_value());
  EXPECT_NEAR(n->distance_m, 1.5, kRes);  // the face x = 2.0
  EXPECT_NEAR(n->point.x(), 2.0, kRes);
  EXPECT_NEAR(n->point.y(), 0.3, kRes);
  EXPECT_NEAR(n->distance_m, (n->point - Vec3(0.5, 0.3, 0.1)).norm(), 1e-6);
  const auto inside = q->nearestObstacle(Vec3(2.1, 0, 0));
  ASSERT_TRUE(inside.has_value());
  EXPECT_NEAR(inside->distance_m, 0.0, 1e-9);
  EXPECT_NEAR(q->clearance(Vec3(1.0, 0, 0), RobotBody::sphere(0.3)), 0.7, kRes);
  EXPECT_NEAR(q->clearance(Vec3(1.0, 0, 0), RobotBody::box(Vec3(0.6, 0.6, 0.6))), 0.7, kRes);
  EXPECT_LE(q->clearance(Vec3(2.1, 0, 0), RobotBody::box(Vec3(0.6, 0.6, 0.6))), 0.0);
}

TEST_P(MapConformance, ObstaclesWithinMatchTheWallVoxels) {
  const ObstacleQueryPtr q = insertWall();
  const Vec3 c(2.1, 0.0, 0.0);
  const double r = 0.45;
  const std::vector<Vec3> got = q->obstaclesWithin(c, r);
  for (const Vec3& p : got) {
    EXPECT_LE((p - c).norm(), r + 1e-9);
    EXPECT_NEAR(p.x(), 2.1, kRes) << p.transpose();
  }
  // Every wall voxel clearly inside the ball is reported (within one voxel of each one).
  for (const Vec3& w : toVec3(wall())) {
    if ((w - c).norm() > r - kRes) continue;
    bool found = false;
    for (const Vec3& p : got) found = found || (p - w).norm() <= kRes + 1e-9;
    EXPECT_TRUE(found) << "wall voxel " << w.transpose() << " not reported";
  }
  EXPECT_GE(got.size(), 9u);
}

// Random queries against FCL over the voxels of the same cloud: answers must agree wherever
// the reference clearance is more than one voxel from contact.
TEST_P(MapConformance, AgreesWithFclReferenceAwayFromContact) {
  PointCloud cloud = wall();
  for (double z = -0.9; z < 1.0; z += kRes) cloud.points.emplace_back(0.9, -1.1, z);  // a pole
  map_->insert(cloud, Pose());
  const ObstacleQueryPtr q = map_->snapshot();
  FclWorld ref(kRes);
  ref.addVoxels(toVec3(cloud), kRes);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.5, 3.0), uy(-3.0, 3.0), uz(-1.5, 1.5);
  int checked = 0;
  for (int i = 0; i < 1500; ++i) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    for (const RobotBody& body : {RobotBody::sphere(0.3), RobotBody::box(Vec3(0.5, 0.3, 0.4))}) {
      if (std::abs(ref.clearance(p, body)) <= kRes) continue;
      ++checked;
      ASSERT_EQ(q->isFree(p, body), ref.isFree(p, body)) << "at " << p.transpose();
    }
    const auto n = q->nearestObstacle(p);
    const auto m = ref.nearestObstacle(p);
    ASSERT_TRUE(n && m);
    EXPECT_NEAR(n->distance_m, m->distance_m, kRes) << "at " << p.transpose();
  }
  EXPECT_GT(checked, 1500);
}

// Stricter, for backends on OctoMap's grid alignment (all current ones; see
// mavplan/voxel_geometry.hpp): one insert marks exactly the cloud's voxels, so
// isFree and isSegmentFree agree with FCL everywhere except exact ties, and nearestObstacle
// to within FCL's tolerance. Box sweeps are excluded: both sides are conservative covers.
TEST_P(MapConformance, ExactOnTheSharedVoxelGrid) {
  PointCloud cloud = wall();
  for (double z = -0.9; z < 1.0; z += kRes) cloud.points.emplace_back(0.9, -1.1, z);
  map_->insert(cloud, Pose());
  const ObstacleQueryPtr q = map_->snapshot();
  FclWorld ref(kRes);
  ref.addVoxels(toVec3(cloud), kRes);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(-0.5, 3.0), uy(-3.0, 3.0), uz(-1.5, 1.5), ur(0.05, 0.5);
  for (int i = 0; i < 1500; ++i) {
    const Vec3 p(ux(rng), uy(rng), uz(rng)), d(uy(rng), uy(rng), uz(rng));
    const RobotBody sphere = RobotBody::sphere(ur(rng)),
                    box = RobotBody::box(Vec3(ur(rng), ur(rng), ur(rng)) * 2);
    if (std::abs(ref.clearance(p, sphere)) > 1e-6) {
      ASSERT_EQ(q->isFree(p, sphere), ref.isFree(p, sphere)) << p.transpose() << " r " << sphere.radius_m;
    }
    if (std::abs(ref.clearance(p, box)) > 1e-6) {
      ASSERT_EQ(q->isFree(p, box), ref.isFree(p, box)) << p.transpose();
    }
    // Segments: skip those passing within 1e-3 of contact (FCL's capsule test is GJK). The
    // clearance is 1-Lipschitz, so samples spaced s apart bound its minimum to within s/2.
    constexpr int kSamples = 50;
    const double band = 0.5 * d.norm() / kSamples + 1e-3;
    bool tie = false;
    for (int k = 0; k <= kSamples && !tie; ++k)
      tie = std::abs(ref.clearance(p + d * (static_cast<double>(k) / kSamples), sphere)) < band;
    if (!tie) {
      ASSERT_EQ(q->isSegmentFree(p, p + d, sphere), ref.isSegmentFree(p, p + d, sphere))
          << p.transpose() << " -> " << (p + d).transpose();
    }
    ASSERT_NEAR(q->nearestObstacle(p)->distance_m, ref.nearestObstacle(p)->distance_m, 1e-5) << p.transpose();
  }
}

TEST_P(MapConformance, NonFinitePointsAreIgnored) {
  PointCloud cloud = wall();
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  cloud.points.emplace_back(nan, 0.f, 0.f);
  cloud.points.emplace_back(0.5f, inf, 0.f);
  cloud.points.emplace_back(-inf, nan, inf);
  map_->insert(cloud, Pose());
  const ObstacleQueryPtr q = map_->snapshot();
  EXPECT_FALSE(q->isFree(Vec3(2.1, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_TRUE(q->isFree(Vec3(0.5, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_NEAR(q->nearestObstacle(Vec3(0.5, 0, 0))->distance_m, 1.5, kRes);

  PointCloud all_nan;
  all_nan.points.assign(1000, Eigen::Vector3f::Constant(nan));
  const PluginEntry& entry = catalog().find(PluginKind::Map, GetParam());
  const auto other = makeMap(entry, defaultParamValues(entry.cls->params));
  other->insert(all_nan, Pose());
  EXPECT_FALSE(other->snapshot()->nearestObstacle(Vec3::Zero()).has_value());
  other->insert(PointCloud(), Pose());  // empty cloud
  EXPECT_TRUE(other->snapshot()->isFree(Vec3::Zero(), RobotBody::sphere(1.0)));
}

TEST_P(MapConformance, PointsFarOutsideTheMapAreHandled) {
  PointCloud cloud = wall();
  for (float d : {60.f, 1e4f, 1e7f, 1e30f}) {
    cloud.points.emplace_back(d, 0.f, 0.f);
    cloud.points.emplace_back(-d, d, -d);
  }
  map_->insert(cloud, Pose());
  const ObstacleQueryPtr q = map_->snapshot();
  EXPECT_FALSE(q->isFree(Vec3(2.1, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_TRUE(q->isFree(Vec3(1.0, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_TRUE(q->isFree(Vec3(1e30, 0, 0), RobotBody::sphere(0.3)));  // far queries do not crash
  const auto n = q->nearestObstacle(Vec3(0.5, 0, 0));
  ASSERT_TRUE(n.has_value());
  EXPECT_NEAR(n->distance_m, 1.5, kRes);
  const auto far = q->nearestObstacle(Vec3(-1e6, 0, 0));
  ASSERT_TRUE(far.has_value());
  EXPECT_TRUE(std::isfinite(far->distance_m));
}

TEST_P(MapConformance, SnapshotStaysUnchangedAfterLaterInserts) {
  const ObstacleQueryPtr before = insertWall();
  // Move the sensor and see a different wall: the old snapshot must not notice.
  Pose moved;
  moved.position = Vec3(0, 1.0, 0);
  PointCloud other;
  for (double x = -1.9; x < 2.0; x += kRes)
    for (double z = -0.9; z < 1.0; z += kRes) other.points.emplace_back(x, 3.1, z);
  map_->insert(other, moved);
  const ObstacleQueryPtr after = map_->snapshot();
  EXPECT_NE(before.get(), after.get());
  EXPECT_FALSE(before->isFree(Vec3(2.1, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_TRUE(before->isFree(Vec3(0, 3.1, 0), RobotBody::sphere(0.3)));
  EXPECT_FALSE(after->isFree(Vec3(0, 3.1, 0), RobotBody::sphere(0.3)));
  EXPECT_NEAR(before->nearestObstacle(Vec3(0.5, 2.5, 0))->distance_m, Vec3(1.5, 0.5, 0).norm(), kRes);
}

// A reader holds a snapshot and fresh ones while the writer keeps inserting: the held one never
// changes, fresh ones are always complete (one of the two walls, never a mix). Run under the
// TSan build as well (docs: plugins/map_*/README.md).
TEST_P(MapConformance, SnapshotsAreConsistentWhileAnotherThreadInserts) {
  const ObstacleQueryPtr held = insertWall();
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int i = 0; i < 40; ++i) map_->insert(wall(i % 2 == 0 ? 2.9 : 2.1), Pose());
    done = true;
  });
  int reads = 0;
  while (!done || reads < 50) {
    ++reads;
    ASSERT_FALSE(held->isFree(Vec3(2.1, 0, 0), RobotBody::sphere(0.05)));
    ASSERT_TRUE(held->isFree(Vec3(2.9, 0, 0), RobotBody::sphere(0.05)));
    const ObstacleQueryPtr fresh = map_->snapshot();
    const auto n = fresh->nearestObstacle(Vec3(0.5, 0, 0));
    ASSERT_TRUE(n.has_value());
    // Nearest face: x = 2.0 (first wall) or 2.8 (second, when the first was cleared or never
    // inserted in that snapshot); nothing in between.
    const double d = n->distance_m;
    ASSERT_TRUE(std::abs(d - 1.5) <= kRes || std::abs(d - 2.3) <= kRes) << d;
  }
  writer.join();
}

INSTANTIATE_TEST_SUITE_P(Backends, MapConformance,
                         ::testing::Values("mavplan::RTreeMap", "mavplan::RingBufferMap",
                                           "mavplan::OctoMapMap"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param.substr(info.param.find("::") + 2);
                         });

// Backend-specific: the ring buffer follows the sensor and forgets what scrolls out.
TEST(RingBufferMap, RecentresOnTheSensorAndForgetsWhatScrollsOut) {
  const PluginEntry& entry = catalog().find(PluginKind::Map, "mavplan::RingBufferMap");
  const auto map = makeMap(entry, defaultParamValues(entry.cls->params));
  map->insert(wall(), Pose());
  Pose far;
  far.position = Vec3(30, 0, 0);  // 64 voxels * 0.2 m = 12.8 m buffer: the wall scrolls out
  PointCloud near_far;
  near_far.points.emplace_back(31.1f, 0.1f, 0.1f);
  map->insert(near_far, far);
  const ObstacleQueryPtr q = map->snapshot();
  EXPECT_TRUE(q->isFree(Vec3(2.1, 0, 0), RobotBody::sphere(0.3)));
  EXPECT_FALSE(q->isFree(Vec3(31.1, 0.1, 0.1), RobotBody::sphere(0.1)));
  EXPECT_EQ(q->obstaclesWithin(Vec3(30, 0, 0), 20.0).size(), 1u);
}

// Backend-specific: after the buffer moved by an amount that is not a whole block (the
// occupancy is stored in 4x4x4 blocks that wrap around), nearestObstacle and isFree are still
// exact against FCL over the same voxels, inside and outside the buffer.
TEST(RingBufferMap, ExactAfterMovingByAnOddNumberOfVoxels) {
  const PluginEntry& entry = catalog().find(PluginKind::Map, "mavplan::RingBufferMap");
  const auto map = makeMap(entry, defaultParamValues(entry.cls->params));
  map->insert(wall(), Pose());
  Pose moved;
  moved.position = Vec3(1.3, -0.7, 0.5);  // 6, -3 and 2 voxels: blocks wrap on every axis
  PointCloud cloud = wall();
  for (double z = -0.9; z < 1.0; z += kRes) cloud.points.emplace_back(-1.9, 1.3, z);
  map->insert(cloud, moved);
  const ObstacleQueryPtr q = map->snapshot();
  FclWorld ref(kRes);
  ref.addVoxels(toVec3(cloud), kRes);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-9.0, 9.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const auto n = q->nearestObstacle(p), m = ref.nearestObstacle(p);
    ASSERT_TRUE(n && m);
    ASSERT_NEAR(n->distance_m, m->distance_m, 1e-6) << p.transpose();
    if (std::abs(ref.clearance(p, RobotBody::sphere(0.4))) > 1e-6) {
      ASSERT_EQ(q->isFree(p, RobotBody::sphere(0.4)), ref.isFree(p, RobotBody::sphere(0.4))) << p.transpose();
    }
  }
}

// Backend-specific: OctoMap and the ring buffer clear free space along rays; the R-tree map
// holds exactly the latest cloud.
TEST(MapBackends, FreeSpaceClearingAlongRays) {
  for (const char* type : {"mavplan::RingBufferMap", "mavplan::OctoMapMap"}) {
    const PluginEntry& entry = catalog().find(PluginKind::Map, type);
    const auto map = makeMap(entry, defaultParamValues(entry.cls->params));
    map->insert(wall(1.1), Pose());                              // a near wall...
    for (int i = 0; i < 5; ++i) map->insert(wall(2.1), Pose());  // ...then seen through repeatedly
    const ObstacleQueryPtr q = map->snapshot();
    EXPECT_TRUE(q->isFree(Vec3(1.1, 0, 0), RobotBody::sphere(0.05))) << type;
    EXPECT_FALSE(q->isFree(Vec3(2.1, 0, 0), RobotBody::sphere(0.05))) << type;
  }
}

}  // namespace
