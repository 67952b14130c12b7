// The voxel grid collider of FclWorld (framework/src/voxel_collider.*) against the analytic
// oracle (one box per voxel, dense sampling along segments) and against FCL's OcTree checks on
// the same voxels (VoxelCollision::Fcl, the previous backend).
#include "analytic_world.hpp"
#include "framework/src/voxel_collider.hpp"
#include "framework/src/voxel_feature_transform.hpp"
#include "test_helpers.hpp"

#include <mavplan/world.hpp>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace mavplan {
namespace {

using test::AnalyticWorld;

constexpr double kRes = 0.1;

Vec3 randomPoint(std::mt19937& rng, double lo = 0.0, double hi = 5.0) {
  std::uniform_real_distribution<double> u(lo, hi);
  return Vec3(u(rng), u(rng), u(rng));
}

// Spheres, boxes of any size, and boxes whose half extents are whole voxels (the collider's
// band-free case): a pool of 32 drawn once, since each new body costs the collider a dilation.
RobotBody randomBody(std::mt19937& rng, int i) {
  static const std::vector<RobotBody> pool = [] {
    std::mt19937 draw(101);
    std::uniform_real_distribution<double> s(0.02, 0.9);
    std::uniform_int_distribution<int> voxels(1, 4);
    std::vector<RobotBody> bodies;
    for (int k = 0; k < 32; ++k) {
      if (k % 4 == 2)
        bodies.push_back(RobotBody::box(2 * kRes * Vec3(voxels(draw), voxels(draw), voxels(draw))));
      else
        bodies.push_back(k % 2 ? RobotBody::sphere(0.5 * s(draw))
                               : RobotBody::box(Vec3(s(draw), s(draw), s(draw))));
    }
    return bodies;
  }();
  std::uniform_int_distribution<int> pick(0, 7);
  return pool[static_cast<std::size_t>(4 * pick(rng) + i % 4)];
}

// Voxel points of a few solid blobs (pruned into big leaves), scattered single voxels and a
// wall one voxel thick, inside [0, 5]^3.
std::vector<Vec3> voxelScene(std::mt19937& rng) {
  std::vector<Vec3> points;
  std::uniform_real_distribution<double> pos(0.5, 4.5), size(0.1, 0.6);
  for (int blob = 0; blob < 6; ++blob) {
    const Vec3 c(pos(rng), pos(rng), pos(rng));
    const Vec3 half(size(rng), size(rng), size(rng));
    for (double x = c.x() - half.x(); x <= c.x() + half.x(); x += kRes)
      for (double y = c.y() - half.y(); y <= c.y() + half.y(); y += kRes)
        for (double z = c.z() - half.z(); z <= c.z() + half.z(); z += kRes) points.emplace_back(x, y, z);
  }
  for (int i = 0; i < 60; ++i) points.push_back(randomPoint(rng, 0.3, 4.7));
  for (double y = 1.0; y < 4.0; y += kRes)
    for (double z = 1.0; z < 3.0; z += kRes) points.emplace_back(2.55, y, z);  // x in [2.5, 2.6)
  return points;
}

struct VoxelTwin {
  std::shared_ptr<FclWorld> grid = std::make_shared<FclWorld>(kRes);
  std::shared_ptr<FclWorld> fcl = std::make_shared<FclWorld>(kRes);
  AnalyticWorld truth;
  explicit VoxelTwin(const std::vector<Vec3>& points) {
    grid->addVoxels(points, kRes, "scene");
    fcl->addVoxels(points, kRes, "scene");
    fcl->setVoxelCollision(VoxelCollision::Fcl);
    truth.addVoxelCloud(points, kRes);
  }
};

TEST(VoxelCollision, GridIsTheDefault) {
  FclWorld world(kRes);
  EXPECT_EQ(world.voxelCollision(), VoxelCollision::Grid);
}

TEST(VoxelCollision, PointChecksAgreeWithTheOracleAndWithFcl) {
  std::mt19937 rng(7);
  const VoxelTwin t(voxelScene(rng));
  int decided_free = 0, decided_hit = 0;
  for (int i = 0; i < 6000; ++i) {
    const Vec3 p = randomPoint(rng);
    const RobotBody body = randomBody(rng, i);
    const double c = t.truth.clearance(p, body);
    if (std::abs(c) < 1e-9) continue;  // touching (below 1 nm): either answer is fine
    const bool free = t.grid->isFree(p, body);
    ASSERT_EQ(free, c > 0.0) << p.transpose() << " clearance " << c << " body " << body.boundingRadius();
    if (std::abs(c) > 1e-6) ASSERT_EQ(free, t.fcl->isFree(p, body)) << p.transpose();
    (c > 0.0 ? decided_free : decided_hit)++;
  }
  EXPECT_GT(decided_free, 500);
  EXPECT_GT(decided_hit, 500);
}

// Spheres of several voxels (the trajectory-aware sampler's trigger and fail-safe balls):
// points near contact, where the grid's band falls back to the exact search over the voxels in
// reach (sphereHitsOccupied), decided as the oracle decides them on both sides.
TEST(VoxelCollision, LargeSpheresNearContactAgreeWithTheOracle) {
  std::mt19937 rng(17);
  const VoxelTwin t(voxelScene(rng));
  // (Few points and radii: the oracle is brute force, and this runs under the sanitizers too.)
  for (const double r : {0.55, 1.0}) {
    const RobotBody body = RobotBody::sphere(r);
    int near_free = 0, near_hit = 0;
    for (int i = 0; i < 5000; ++i) {
      const Vec3 p = randomPoint(rng, -1.0, 6.0);
      const double c = t.truth.clearance(p, body);
      if (std::abs(c) < 1e-9 || std::abs(c) > 0.25) continue;  // touching, or far from contact
      ASSERT_EQ(t.grid->isFree(p, body), c > 0.0)
          << "r " << r << " at " << p.transpose() << " clearance " << c;
      (c > 0.0 ? near_free : near_hit)++;
    }
    EXPECT_GT(near_free, 300) << r;  // about 700 and 550-700 with these seeds
    EXPECT_GT(near_hit, 300) << r;
  }
}

// The grid's segment checks are exact for both bodies: nothing that sampling sees collide is
// called free, and everything clear by more than the sampling step is called free (FCL's box
// sweep is only conservative within a margin; the grid has none).
TEST(VoxelCollision, SegmentChecksAgreeWithDenseSampling) {
  std::mt19937 rng(11);
  const VoxelTwin t(voxelScene(rng));
  const double step = 1e-3;
  int must_free = 0, must_hit = 0;
  std::uniform_real_distribution<double> len(0.05, 2.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 a = randomPoint(rng);
    const Vec3 b = a + randomPoint(rng, -1.0, 1.0).normalized() * len(rng);
    const RobotBody body = randomBody(rng, i);
    const double sampled = t.truth.segmentClearance(a, b, body, step);
    const bool free = t.grid->isSegmentFree(a, b, body);
    if (sampled < -1e-9) {
      ASSERT_FALSE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_hit;
    } else if (sampled > 0.5 * step) {
      ASSERT_TRUE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_free;
    }
    if (body.shape == RobotBody::Shape::Sphere && std::abs(sampled) > 1e-3)
      ASSERT_EQ(free, t.fcl->isSegmentFree(a, b, body));
    if (t.fcl->isSegmentFree(a, b, body)) ASSERT_TRUE(free) << "FCL calls it free, the grid must too";
  }
  EXPECT_GT(must_free, 100);
  EXPECT_GT(must_hit, 100);
  std::printf("segments: %d must be free, %d must hit\n", must_free, must_hit);
}

// Segments shifted until they graze a voxel (clearance within ±4 mm): where a cell walk that
// skipped a cell or a band test that looked at too few voxels would fail first.
TEST(VoxelCollision, GrazingSegmentsAreNeverCalledFreeWhenTheyTouch) {
  std::mt19937 rng(13);
  const VoxelTwin t(voxelScene(rng));
  const double step = 1e-3;
  std::uniform_real_distribution<double> len(0.2, 2.0), target(-0.004, 0.004);
  int grazing = 0, must_hit = 0, must_free = 0;
  for (int i = 0; i < 300; ++i) {
    Vec3 a = randomPoint(rng, 0.5, 4.5);
    Vec3 b = a + randomPoint(rng, -1.0, 1.0).normalized() * len(rng);
    const RobotBody body = randomBody(rng, i);
    const double goal = target(rng);
    for (int iter = 0; iter < 4; ++iter) {
      const auto check = t.truth.checkPath({a, b}, body, step);
      if (!std::isfinite(check.min_clearance)) break;
      const Vec3 towards = t.truth.nearestPoint(check.worst) - check.worst;
      if (towards.norm() < 1e-9) break;
      const Vec3 shift = towards.normalized() * (check.min_clearance - goal);
      a += shift;
      b += shift;
    }
    const double sampled = t.truth.segmentClearance(a, b, body, step);
    if (std::abs(sampled) < 0.01) ++grazing;
    const bool free = t.grid->isSegmentFree(a, b, body);
    if (sampled < -1e-9) {
      ASSERT_FALSE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_hit;
    } else if (sampled > 0.5 * step) {
      ASSERT_TRUE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_free;
    }
  }
  std::printf("grazing: %d within 1 cm, %d must hit, %d must be free\n", grazing, must_hit, must_free);
  EXPECT_GT(grazing, 100);
  EXPECT_GT(must_hit, 50);
}

// A wall one voxel thick between two free endpoints, crossed at many angles by both bodies.
TEST(VoxelCollision, ThinWallIsNeverCrossed) {
  std::vector<Vec3> wall;
  for (double y = -2.0; y < 2.0; y += kRes)
    for (double z = -2.0; z < 2.0; z += kRes) wall.emplace_back(0.05, y + 0.05, z + 0.05);
  FclWorld world(kRes);
  world.addVoxels(wall, kRes);
  int crossings = 0;
  for (const RobotBody& body : {RobotBody::sphere(0.01), RobotBody::sphere(0.2),
                                RobotBody::box(Vec3(0.02, 0.3, 0.1)), RobotBody::box(Vec3(0.4, 0.4, 0.4))})
    for (int k = 0; k < 24; ++k) {
      const double angle = -1.2 + 2.4 * k / 23.0;
      const Vec3 dir(std::cos(angle), std::sin(angle) * 0.6, std::sin(angle) * 0.3);
      const Vec3 a = Vec3(0.05, 0.013, -0.021) - dir, b = Vec3(0.05, 0.013, -0.021) + dir;
      ASSERT_TRUE(world.isFree(a, body) && world.isFree(b, body));
      EXPECT_FALSE(world.isSegmentFree(a, b, body)) << "angle " << angle;
      ++crossings;
    }
  EXPECT_EQ(crossings, 96);
}

TEST(VoxelCollision, PrunedLeavesAndObservedFreeVoxels) {
  auto tree = std::make_shared<octomap::OcTree>(kRes);
  for (double x = 0.05; x < 0.8; x += kRes)  // an 8^3 block: prunes into one 0.8 m leaf
    for (double y = 0.05; y < 0.8; y += kRes)
      for (double z = 0.05; z < 0.8; z += kRes) tree->updateNode(octomap::point3d(x, y, z), true);
  tree->updateNode(octomap::point3d(2.05f, 2.05f, 2.05f), false);  // observed free: not an obstacle
  tree->updateInnerOccupancy();
  tree->prune();
  ASSERT_LT(tree->getNumLeafNodes(), 10u);
  FclWorld world(kRes);
  world.addOctree(tree);
  const RobotBody tiny = RobotBody::sphere(0.001);
  EXPECT_FALSE(world.isFree(Vec3(0.4, 0.4, 0.4), tiny));
  EXPECT_FALSE(world.isFree(Vec3(0.79, 0.01, 0.5), tiny));
  EXPECT_TRUE(world.isFree(Vec3(0.802, 0.4, 0.4), tiny));
  EXPECT_TRUE(world.isFree(Vec3(2.05, 2.05, 2.05), tiny));
  EXPECT_FALSE(world.isSegmentFree(Vec3(-1, 0.4, 0.4), Vec3(2, 0.4, 0.4), tiny));
  EXPECT_TRUE(world.isSegmentFree(Vec3(-1, 0.4, 0.9), Vec3(2, 0.4, 0.9), RobotBody::sphere(0.099)));
  EXPECT_FALSE(world.isSegmentFree(Vec3(-1, 0.4, 0.9), Vec3(2, 0.4, 0.9), RobotBody::sphere(0.101)));
  EXPECT_TRUE(world.isSegmentFree(Vec3(-1, 0.4, 0.95), Vec3(2, 0.4, 0.95), RobotBody::box(Vec3(1, 1, 0.29))));
  EXPECT_FALSE(
      world.isSegmentFree(Vec3(-1, 0.4, 0.95), Vec3(2, 0.4, 0.95), RobotBody::box(Vec3(1, 1, 0.31))));
}

// Voxels kilometres apart make a bounding box too large for a grid: FCL answers them instead,
// with the same results.
TEST(VoxelCollision, HugeExtentFallsBackToFcl) {
  FclWorld world(kRes);
  world.addVoxels({Vec3(0.05, 0.05, 0.05), Vec3(3000.05, 3000.05, 3000.05)}, kRes);
  const RobotBody ball = RobotBody::sphere(0.2);
  EXPECT_FALSE(world.isFree(Vec3(0.2, 0.05, 0.05), ball));
  EXPECT_TRUE(world.isFree(Vec3(0.4, 0.05, 0.05), ball));
  EXPECT_FALSE(world.isFree(Vec3(3000.2, 3000.05, 3000.05), ball));
  EXPECT_FALSE(world.isSegmentFree(Vec3(-1, 0.05, 0.05), Vec3(1, 0.05, 0.05), ball));
}

// Distances on a pure voxel world come from the grid (VoxelCollider::distanceTo), not FCL:
// nearestObstacle is the closest point of the closest voxel box, exactly, and a box body's
// clearance the exact gap between boxes (negative when overlapping), both as the oracle says and
// as FCL says on the same voxels.
TEST(VoxelCollision, DistancesAgreeWithTheOracleAndWithFcl) {
  std::mt19937 rng(23);
  const VoxelTwin t(voxelScene(rng));
  int outside = 0, inside = 0, box_apart = 0, box_overlap = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p = randomPoint(rng, -1.0, 6.0);
    const double truth = t.truth.pointDistance(p);
    const auto nearest = t.grid->nearestObstacle(p);
    ASSERT_TRUE(nearest.has_value());
    if (truth > 1e-9) {
      ++outside;
      ASSERT_NEAR(nearest->distance_m, truth, 1e-9) << p.transpose();
      EXPECT_NEAR((nearest->point - p).norm(), nearest->distance_m, 1e-9);
      EXPECT_LE(t.truth.pointDistance(nearest->point), 1e-9) << "the point lies on a voxel";
      const auto by_fcl = t.fcl->nearestObstacle(p);
      ASSERT_TRUE(by_fcl.has_value());
      EXPECT_NEAR(nearest->distance_m, by_fcl->distance_m, 1e-6) << p.transpose();
    } else if (truth < -1e-9) {
      ++inside;
      EXPECT_EQ(nearest->distance_m, 0.0);
      EXPECT_EQ(nearest->point, p);
    }
    const RobotBody box = RobotBody::box(Vec3(0.05, 0.05, 0.05) + 0.6 * (randomPoint(rng, 0.0, 1.0)));
    const double box_truth = t.truth.clearance(p, box), box_grid = t.grid->clearance(p, box);
    if (box_truth > 1e-9) {
      ++box_apart;
      ASSERT_NEAR(box_grid, box_truth, 1e-9) << p.transpose();
      EXPECT_NEAR(box_grid, t.fcl->clearance(p, box), 1e-6) << p.transpose();
    } else if (box_truth < -1e-9) {
      ++box_overlap;  // minus the deepest overlap, exact for boxes
      EXPECT_NEAR(box_grid, box_truth, 1e-9) << p.transpose();
    }
  }
  EXPECT_GT(outside, 1000);
  EXPECT_GT(inside, 25);
  EXPECT_GT(box_apart, 500);
  EXPECT_GT(box_overlap, 100);
  // Far away: the search doubles its cube out to the voxels.
  const Vec3 far(300.0, -200.0, 40.0);
  EXPECT_NEAR(t.grid->nearestObstacle(far)->distance_m, t.truth.pointDistance(far), 1e-9);
  // Not finite: FCL's answer (no grid search), and no crash.
  (void)t.grid->nearestObstacle(Vec3(std::nan(""), 0, 0));
}

// The feature transform against brute force on random grids, sparse and dense, of odd sizes:
// each cell's feature is occupied and exactly as near (in squared centre distance) as the
// nearest occupied cell.
TEST(VoxelCollision, FeatureTransformIsExact) {
  std::mt19937 rng(5);
  for (const double density : {0.002, 0.03, 0.4}) {
    detail::CellBits grid;
    grid.resize(23, 17, 11);
    std::bernoulli_distribution occupied(density);
    std::vector<std::array<std::int64_t, 3>> cells;
    for (std::int64_t z = 0; z < grid.nz; ++z)
      for (std::int64_t y = 0; y < grid.ny; ++y)
        for (std::int64_t x = 0; x < grid.nx; ++x)
          if (occupied(rng)) {
            grid.set(x, y, z);
            cells.push_back({x, y, z});
          }
    ASSERT_FALSE(cells.empty());
    const std::vector<std::int32_t> feature = detail::nearestOccupiedCells(grid);
    ASSERT_EQ(feature.size(), static_cast<std::size_t>(grid.nx * grid.ny * grid.nz));
    for (std::int64_t z = 0; z < grid.nz; ++z)
      for (std::int64_t y = 0; y < grid.ny; ++y)
        for (std::int64_t x = 0; x < grid.nx; ++x) {
          std::int64_t best = std::numeric_limits<std::int64_t>::max();
          for (const auto& c : cells)
            best =
                std::min(best, (c[0] - x) * (c[0] - x) + (c[1] - y) * (c[1] - y) + (c[2] - z) * (c[2] - z));
          const std::int32_t f = feature[static_cast<std::size_t>((z * grid.ny + y) * grid.nx + x)];
          ASSERT_GE(f, 0);
          const std::int64_t fx = f % grid.nx, fy = (f / grid.nx) % grid.ny, fz = f / (grid.nx * grid.ny);
          ASSERT_TRUE(grid.get(fx, fy, fz));
          ASSERT_EQ((fx - x) * (fx - x) + (fy - y) * (fy - y) + (fz - z) * (fz - z), best)
              << "cell " << x << " " << y << " " << z << ", density " << density;
        }
  }
  detail::CellBits empty;
  empty.resize(4, 3, 2);
  for (const std::int32_t f : detail::nearestOccupiedCells(empty)) EXPECT_EQ(f, -1);
}

// roughNearestObstacle: a point on a voxel, within the stated slack of the nearest, from the
// distance field inside the voxels' box; the exact answer when the slack is below the field's
// bound or the point lies outside that box.
TEST(VoxelCollision, RoughNearestObstacleIsWithinItsSlack) {
  std::mt19937 rng(29);
  const VoxelTwin t(voxelScene(rng));
  const double slack = detail::VoxelCollider::kFieldSlack * kRes;
  int near = 0, exact = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p = randomPoint(rng, -1.0, 6.0);
    const auto nearest = t.grid->nearestObstacle(p);
    const auto rough = t.grid->roughNearestObstacle(p, slack);
    ASSERT_TRUE(nearest && rough);
    ASSERT_GE(rough->distance_m, nearest->distance_m - 1e-9) << p.transpose();
    ASSERT_LE(rough->distance_m, nearest->distance_m + slack) << p.transpose();
    EXPECT_NEAR((rough->point - p).norm(), rough->distance_m, 1e-9);
    EXPECT_LE(t.truth.pointDistance(rough->point), 1e-9) << "the point lies on a voxel";
    if (nearest->distance_m == 0.0) EXPECT_EQ(rough->distance_m, 0.0) << "inside a voxel";
    near += rough->distance_m > nearest->distance_m + 1e-9;
    const auto tight = t.grid->roughNearestObstacle(p, 0.9 * slack);
    ASSERT_TRUE(tight.has_value());
    exact += tight->distance_m == nearest->distance_m;
  }
  EXPECT_GT(near, 10) << "the field answered, not the exact search (it is mostly exact too)";
  EXPECT_EQ(exact, 3000) << "below the field's bound the answer is exact";
  EXPECT_FALSE(FclWorld(kRes).roughNearestObstacle(Vec3::Zero(), 1.0).has_value()) << "empty world";
  (void)t.grid->roughNearestObstacle(Vec3(std::nan(""), 0, 0), slack);  // no crash
}

// obstacleNear: true whenever a voxel lies within the distance, false whenever none lies within
// the distance plus the slack (one bit of the ball's dilation for a slack of kBandSlack voxels);
// exact below that slack, and for NaN never "nothing near".
TEST(VoxelCollision, ObstacleNearHoldsItsSlack) {
  std::mt19937 rng(31);
  const VoxelTwin t(voxelScene(rng));
  const double slack = detail::VoxelCollider::kBandSlack * kRes;
  for (const double d : {0.3, 0.5, 1.0}) {
    const RobotBody ball = RobotBody::sphere(d);
    int loose = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vec3 p = randomPoint(rng, -1.5, 6.5);
      const double c = t.truth.clearance(p, ball);  // the nearest voxel's distance minus d
      const bool near = t.grid->obstacleNear(p, d, slack);
      if (c < -1e-9) ASSERT_TRUE(near) << "d " << d << " at " << p.transpose() << " clearance " << c;
      if (c > slack + 1e-9) ASSERT_FALSE(near) << "d " << d << " at " << p.transpose() << " clearance " << c;
      loose += near && c > 1e-9;
      if (std::abs(c) > 1e-9)
        ASSERT_EQ(t.grid->obstacleNear(p, d, 0.9 * slack), c < 0.0) << "exact below the slack, d " << d;
    }
    EXPECT_GT(loose, 10) << "the dilation's bit answered at borders, d " << d;
  }
  EXPECT_FALSE(FclWorld(kRes).obstacleNear(Vec3::Zero(), 1.0, 1.0)) << "empty world";
  EXPECT_TRUE(t.grid->obstacleNear(Vec3(std::nan(""), 0, 0), 1.0, slack));
  EXPECT_FALSE(t.grid->obstacleNear(Vec3(1e6, 0, 0), 1.0, slack)) << "far outside the grid";
  for (const double bad : {std::nan(""), -1.0, std::numeric_limits<double>::infinity()})
    EXPECT_TRUE(t.grid->obstacleNear(Vec3(2, 2, 2), bad, slack)) << "no valid radius: " << bad;
  // isFree with such a body is a clear error (the planner's solve() reports it), not a dilation
  // built from an undefined integer conversion, nor one more for every NaN query.
  for (const double bad : {std::nan(""), -1.0, std::numeric_limits<double>::infinity()}) {
    const std::string what = mavplan::test::messageOf<std::invalid_argument>(
        [&] { t.grid->isFree(Vec3(2, 2, 2), RobotBody::sphere(bad)); });
    EXPECT_NE(what.find("sphere of no valid radius"), std::string::npos) << what;
  }
  const std::string what = mavplan::test::messageOf<std::invalid_argument>(
      [&] { t.grid->isFree(Vec3(2, 2, 2), RobotBody::box(Vec3(1, std::nan(""), 1))); });
  EXPECT_NE(what.find("box of no valid size"), std::string::npos) << what;
}

// Points and segments kilometres away from the voxels, and non-finite ones.
TEST(VoxelCollision, QueriesFarAwayAndNonFinite) {
  FclWorld world(kRes);
  world.addVoxels({Vec3(0.05, 0.05, 0.05)}, kRes);
  const RobotBody ball = RobotBody::sphere(0.2);
  const double nan = std::nan("");
  EXPECT_TRUE(world.isFree(Vec3(1e6, -1e6, 0), ball));
  EXPECT_TRUE(world.isSegmentFree(Vec3(1e6, 0, 0), Vec3(-1e6, 5, 0), ball));
  EXPECT_FALSE(world.isSegmentFree(Vec3(1e6, 0.05, 0.05), Vec3(-1e6, 0.05, 0.05), ball));
  EXPECT_FALSE(world.isFree(Vec3(nan, 0, 0), ball));
  EXPECT_FALSE(world.isSegmentFree(Vec3(0, 0, 0), Vec3(nan, 0, 0), ball));
  EXPECT_FALSE(world.isSegmentFree(Vec3(0, 0, 0), Vec3(1e300, 0, 0), ball));
}

// Primitives and voxels in one world: each answered by its own backend, both respected.
TEST(VoxelCollision, PrimitivesBesideVoxels) {
  FclWorld world(kRes);
  world.addVoxels({Vec3(0.05, 0.05, 0.05)}, kRes);
  world.addBox(Vec3(3, 0, 0), Vec3(0.2, 0.2, 0.2));
  const RobotBody ball = RobotBody::sphere(0.2);
  EXPECT_FALSE(world.isFree(Vec3(0.2, 0.05, 0.05), ball));
  EXPECT_FALSE(world.isFree(Vec3(3.2, 0, 0), ball));
  EXPECT_TRUE(world.isFree(Vec3(1.5, 0, 0), ball));
  EXPECT_FALSE(world.isSegmentFree(Vec3(1.5, 0, 0), Vec3(4, 0, 0), ball));
  EXPECT_FALSE(world.isSegmentFree(Vec3(1.5, 0, 0), Vec3(4, 0, 0), RobotBody::box(Vec3(0.3, 0.3, 0.3))));
  EXPECT_TRUE(world.isSegmentFree(Vec3(1.5, 0, 0), Vec3(2.5, 0, 0), ball));
}

// Several threads, two bodies each, racing the lazy build of the grid, of both dilations and of
// the distance field (run under MAVPLAN_SANITIZE=thread too): every answer equals the serial one.
TEST(VoxelCollision, ConcurrentQueriesWithSeveralBodies) {
  std::mt19937 rng(17);
  const auto points = voxelScene(rng);
  FclWorld serial(kRes), shared(kRes);
  serial.addVoxels(points, kRes);
  shared.addVoxels(points, kRes);
  const RobotBody bodies[] = {RobotBody::sphere(0.3), RobotBody::box(Vec3(0.5, 0.4, 0.3))};
  std::vector<Vec3> from, to;
  for (int i = 0; i < 400; ++i) {
    from.push_back(randomPoint(rng));
    to.push_back(randomPoint(rng));
  }
  // Every third query also asks for a rough nearest obstacle (racing the distance field's build),
  // and every fifth whether a 0.7 m ball is near one (racing that ball's dilation).
  const double slack = 3.0 * kRes;
  auto answer = [&](const FclWorld& world, std::size_t i) {
    const RobotBody& body = bodies[i % 2];
    bool free = world.isFree(from[i], body) && world.isSegmentFree(from[i], to[i], body);
    if (i % 5 == 0) free = free != world.obstacleNear(from[i], 0.7, slack);
    const double rough = i % 3 == 0 ? world.roughNearestObstacle(from[i], slack)->distance_m : 0.0;
    return std::make_pair(free, rough);
  };
  std::vector<std::pair<bool, double>> expected(from.size());
  for (std::size_t i = 0; i < from.size(); ++i) expected[i] = answer(serial, i);
  std::vector<std::vector<std::pair<bool, double>>> got(4, std::vector<std::pair<bool, double>>(from.size()));
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < got.size(); ++k)
    threads.emplace_back([&, k] {
      for (std::size_t n = 0; n < from.size(); ++n) {
        const std::size_t i = (n + 101 * k) % from.size();  // each thread starts elsewhere
        got[k][i] = answer(shared, i);
      }
    });
  for (auto& t : threads) t.join();
  for (const auto& g : got) EXPECT_EQ(g, expected);
}

}  // namespace
}  // namespace mavplan
