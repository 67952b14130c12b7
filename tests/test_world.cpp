// FclWorld and the OMPL glue, checked against the independent analytic oracle.
#include "analytic_world.hpp"

#include <mavplan/ompl_collision.hpp>
#include <mavplan/world.hpp>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

namespace mavplan {
namespace {

using test::AnalyticWorld;

const RobotBody kBall = RobotBody::sphere(0.3);
const RobotBody kCrate = RobotBody::box(Vec3(0.6, 0.4, 0.2));

// The same obstacles in FCL and in the oracle.
struct Twin {
  std::shared_ptr<FclWorld> world = std::make_shared<FclWorld>(0.1);
  AnalyticWorld truth;
  void box(const Vec3& c, const Vec3& size, const std::string& name = "") {
    world->addBox(c, size, name);
    truth.addBox(c, size);
  }
  void sphere(const Vec3& c, double r, const std::string& name = "") {
    world->addSphere(c, r, name);
    truth.addSphere(c, r);
  }
  void cylinder(const Vec3& c, double r, double h, const std::string& name = "") {
    world->addCylinder(c, r, h, name);
    truth.addCylinder(c, r, h);
  }
};

// Box (4..6)^3, sphere at (2, 2, 2) r 1, cylinder at (7, 3) r 0.5 with z 2..6.
Twin mixedWorld() {
  Twin t;
  t.box(Vec3(5, 5, 5), Vec3(2, 2, 2), "crate");
  t.sphere(Vec3(2, 2, 2), 1.0, "ball");
  t.cylinder(Vec3(7, 3, 4), 0.5, 4.0, "trunk");
  return t;
}

Twin randomWorld(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> pos(1.0, 9.0), size(0.05, 2.0);
  Twin t;
  for (int i = 0; i < count; ++i) {
    const Vec3 c(pos(rng), pos(rng), pos(rng));
    switch (i % 3) {
      case 0:
        t.box(c, Vec3(size(rng), size(rng), size(rng)));
        break;
      case 1:
        t.sphere(c, 0.5 * size(rng));
        break;
      default:
        t.cylinder(c, 0.5 * size(rng), 2.0 * size(rng));
        break;
    }
  }
  return t;
}

Vec3 randomPoint(std::mt19937& rng, double lo = 0.0, double hi = 10.0) {
  std::uniform_real_distribution<double> u(lo, hi);
  return Vec3(u(rng), u(rng), u(rng));
}

// The box-body sweep may report "not free" only when the true swept volume comes within this
// distance of an obstacle (see FclWorld::isSegmentFree: spacing s, margin s/2).
double boxSweepMargin(const FclWorld& world, const RobotBody& body) {
  return 0.25 * std::min(world.resolution_m(), 0.5 * body.size_m.minCoeff());
}

// ---- The oracle itself, on hand-computed values.

TEST(AnalyticWorld, HandComputedDistances) {
  AnalyticWorld w;
  w.addBox(Vec3(0, 0, 0), Vec3(2, 2, 2));
  EXPECT_NEAR(w.pointDistance(Vec3(3, 0, 0)), 2.0, 1e-12);
  EXPECT_NEAR(w.pointDistance(Vec3(2, 2, 1)), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(w.pointDistance(Vec3(0.5, 0, 0)), -0.5, 1e-12);
  EXPECT_NEAR(w.clearance(Vec3(3, 0, 0), RobotBody::sphere(0.5)), 1.5, 1e-12);
  EXPECT_NEAR(w.clearance(Vec3(2, 2, 0), RobotBody::box(Vec3(1, 1, 1))), std::sqrt(0.5), 1e-12);

  AnalyticWorld c;
  c.addCylinder(Vec3(0, 0, 0), 1.0, 2.0);  // z -1..1
  EXPECT_NEAR(c.pointDistance(Vec3(3, 0, 0)), 2.0, 1e-12);
  EXPECT_NEAR(c.pointDistance(Vec3(2, 0, 2)), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.pointDistance(Vec3(0, 0, 3)), 2.0, 1e-12);
  // Box body 1 x 1 x 1 centred at (2, 2, 0): its corner (1.5, 1.5) is sqrt(4.5) from the axis.
  EXPECT_NEAR(c.clearance(Vec3(2, 2, 0), RobotBody::box(Vec3(1, 1, 1))), std::sqrt(4.5) - 1.0, 1e-12);
  EXPECT_NEAR(c.nearestPoint(Vec3(3, 0, 5)).z(), 1.0, 1e-12);

  AnalyticWorld s;
  s.addSphere(Vec3(0, 0, 0), 1.0);
  EXPECT_NEAR(s.clearance(Vec3(0, 0, 3), RobotBody::box(Vec3(2, 2, 2))), 1.0, 1e-12);
  EXPECT_NEAR(s.clearance(Vec3(2, 2, 2), RobotBody::box(Vec3(2, 2, 2))), std::sqrt(3.0) - 1.0, 1e-12);
}

TEST(AnalyticWorld, CheckPathFindsCollisionBetweenWaypoints) {
  AnalyticWorld w;
  w.addBox(Vec3(5, 5, 5), Vec3(0.001, 1, 1));
  const auto check = w.checkPath({Vec3(4, 5, 5), Vec3(6, 5, 5)}, RobotBody::sphere(0.01));
  EXPECT_FALSE(check.free) << check.describe();
  EXPECT_NEAR(check.worst.x(), 5.0, 1e-3);
  EXPECT_TRUE(w.checkPath({Vec3(4, 6, 5), Vec3(6, 6, 5)}, RobotBody::sphere(0.01)).free);
}

// ---- FclWorld basics.

TEST(FclWorld, EmptyWorld) {
  FclWorld world(0.25);
  EXPECT_EQ(world.obstacleCount(), 0u);
  EXPECT_DOUBLE_EQ(world.resolution_m(), 0.25);
  EXPECT_TRUE(world.isFree(Vec3(1, 2, 3), kBall));
  EXPECT_TRUE(world.isSegmentFree(Vec3(0, 0, 0), Vec3(9, 9, 9), kCrate));
  EXPECT_EQ(world.clearance(Vec3(1, 2, 3), kBall), std::numeric_limits<double>::infinity());
  EXPECT_EQ(world.clearance(Vec3(1, 2, 3), kCrate), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(world.nearestObstacle(Vec3(1, 2, 3)).has_value());
  EXPECT_TRUE(world.obstaclesWithin(Vec3(1, 2, 3), 100.0).empty());
  EXPECT_TRUE(world.collidingObstacles(Vec3(1, 2, 3), kBall).empty());
}

TEST(FclWorld, RejectsBadArguments) {
  EXPECT_THROW(FclWorld(0.0), std::invalid_argument);
  FclWorld world;
  EXPECT_THROW(world.addBox(Vec3::Zero(), Vec3(1, 0, 1)), std::invalid_argument);
  EXPECT_THROW(world.addSphere(Vec3::Zero(), -1.0), std::invalid_argument);
  EXPECT_THROW(world.addCylinder(Vec3::Zero(), 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(world.addVoxels({Vec3::Zero()}, 0.0), std::invalid_argument);
  EXPECT_THROW(world.addOctree(nullptr), std::invalid_argument);
}

// Each probe: a position just outside (free) or just inside (not free) one obstacle's reach.
struct Probe {
  Vec3 p;
  bool free;
};

void expectProbes(const Twin& t, const RobotBody& body, const std::vector<Probe>& probes) {
  for (const Probe& probe : probes) {
    EXPECT_EQ(t.world->isFree(probe.p, body), probe.free) << "at " << probe.p.transpose();
    EXPECT_EQ(t.truth.clearance(probe.p, body) > 0.0, probe.free) << "oracle at " << probe.p.transpose();
  }
}

TEST(FclWorld, SphereBodyAgainstKnownGeometry) {
  const Twin t = mixedWorld();
  const double r = kBall.radius_m, e = 1e-3;
  const Vec3 diag = Vec3::Ones().normalized();
  expectProbes(t, kBall,
               {
                   {Vec3(6 + r + e, 5, 5), true},  // box face
                   {Vec3(6 + r - e, 5, 5), false},
                   {Vec3(5, 4 - r - e, 5), true},
                   {Vec3(5, 4 - r + e, 5), false},
                   {Vec3(6, 6, 6) + diag * (r + e), true},  // box corner
                   {Vec3(6, 6, 6) + diag * (r - e), false},
                   {Vec3(6.25, 6.25, 5), true},                 // 0.354 from the edge: a 0.6 m cube would hit
                   {Vec3(2, 2, 2) + diag * (1 + r + e), true},  // sphere
                   {Vec3(2, 2, 2) + diag * (1 + r - e), false},
                   {Vec3(7.5 + r + e, 3, 4), true},  // cylinder side
                   {Vec3(7.5 + r - e, 3, 4), false},
                   {Vec3(7, 3, 6 + r + e), true},  // cylinder top
                   {Vec3(7, 3, 6 + r - e), false},
                   {Vec3(7.72, 3, 6.22), true},  // beyond the rim edge: sqrt(2) * 0.22 > 0.3
                   {Vec3(7.7, 3, 6.2), false},   // sqrt(2) * 0.2 < 0.3
               });
}

TEST(FclWorld, BoxBodyAgainstKnownGeometry) {
  const Twin t = mixedWorld();
  const Vec3 h = 0.5 * kCrate.size_m;  // 0.3, 0.2, 0.1
  const double e = 1e-3;
  const Vec3 diag = Vec3::Ones().normalized();
  expectProbes(t, kCrate,
               {
                   {Vec3(6 + h.x() + e, 5, 5), true},
                   {Vec3(6 + h.x() - e, 5, 5), false},
                   {Vec3(5, 6 + h.y() + e, 5), true},
                   {Vec3(5, 6 + h.y() - e, 5), false},
                   {Vec3(5, 5, 4 - h.z() - e), true},
                   {Vec3(5, 5, 4 - h.z() + e), false},
                   {Vec3(6.25, 6.15, 5), false},  // corner overlap a sphere of radius 0.3 would miss
                   {Vec3(6 + h.x() + e, 6 + h.y() + e, 5), true},
                   // Body corner along the diagonal from the sphere centre.
                   {Vec3(2, 2, 2) + h + diag * (1 + e), true},
                   {Vec3(2, 2, 2) + h + diag * (1 - e), false},
                   {Vec3(7.5 + h.x() + e, 3, 4), true},  // cylinder side
                   {Vec3(7.5 + h.x() - e, 3, 4), false},
                   {Vec3(7, 3, 6 + h.z() + e), true},  // cylinder top
                   {Vec3(7, 3, 6 + h.z() - e), false},
               });
}

TEST(FclWorld, CollidingObstaclesNamesTheOnesTouched) {
  Twin t = mixedWorld();
  t.box(Vec3(5, 6.9, 5), Vec3(1, 1, 1));  // default name: kind and index
  EXPECT_EQ(t.world->collidingObstacles(Vec3(5, 6.2, 5), kBall),
            (std::vector<std::string>{"crate", "box 3"}));
  EXPECT_EQ(t.world->collidingObstacles(Vec3(2, 2, 3.2), kBall), (std::vector<std::string>{"ball"}));
  EXPECT_TRUE(t.world->collidingObstacles(Vec3(9, 9, 9), kBall).empty());
  EXPECT_EQ(t.world->obstacleCount(), 4u);
}

// ---- Swept volumes.

// A 1 mm plate between two free endpoints: the classic miss of discrete motion checking.
TEST(FclWorld, SegmentThroughThinPlateIsNotFree) {
  Twin t;
  t.box(Vec3(5, 5, 5), Vec3(0.001, 4, 4));
  const double pi = std::acos(-1.0);
  int checked = 0;
  for (const RobotBody& body : {RobotBody::sphere(0.05), RobotBody::box(Vec3(0.1, 0.1, 0.1))}) {
    for (double azimuth : {0.0, 30.0, 60.0, 80.0}) {
      for (double elevation : {0.0, 45.0, -70.0}) {
        const double az = azimuth * pi / 180, el = elevation * pi / 180;
        const Vec3 dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const Vec3 c = Vec3(5, 5, 5) + Vec3(0, 0.3, -0.2);  // crossing point on the plate
        const double half = 0.2 / std::abs(dir.x());        // endpoints 0.2 m either side
        if (half * std::max(std::abs(dir.y()), std::abs(dir.z())) > 1.5) continue;  // would miss the plate
        const Vec3 a = c - half * dir, b = c + half * dir;
        ASSERT_TRUE(t.world->isFree(a, body));
        ASSERT_TRUE(t.world->isFree(b, body));
        EXPECT_FALSE(t.world->isSegmentFree(a, b, body))
            << "azimuth " << azimuth << " elevation " << elevation;
        EXPECT_FALSE(t.world->isSegmentFree(b, a, body));
        EXPECT_FALSE(t.truth.checkPath({a, b}, body).free);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 16);
}

TEST(FclWorld, SegmentJustBesideObstacleIsFree) {
  Twin t;
  t.box(Vec3(5, 5, 5), Vec3(2, 2, 2));
  const double e = 2e-3;
  // Sphere: the capsule is exact in every direction.
  EXPECT_TRUE(t.world->isSegmentFree(Vec3(2, 6 + 0.3 + e, 5), Vec3(8, 6 + 0.3 + e, 5), kBall));
  EXPECT_FALSE(t.world->isSegmentFree(Vec3(2, 6 + 0.3 - e, 5), Vec3(8, 6 + 0.3 - e, 5), kBall));
  const Vec3 diag = Vec3(1, -1, 0).normalized();  // passing the (6, 6) edge diagonally
  const Vec3 off = Vec3(1, 1, 0).normalized();
  EXPECT_TRUE(t.world->isSegmentFree(Vec3(6, 6, 5) + off * (0.3 + e) - 2 * diag,
                                     Vec3(6, 6, 5) + off * (0.3 + e) + 2 * diag, kBall));
  EXPECT_FALSE(t.world->isSegmentFree(Vec3(6, 6, 5) + off * (0.3 - e) - 2 * diag,
                                      Vec3(6, 6, 5) + off * (0.3 - e) + 2 * diag, kBall));
  // Box: along an axis the cover is exact, so a 2 mm gap is enough.
  const double hy = 0.5 * kCrate.size_m.y();
  EXPECT_TRUE(t.world->isSegmentFree(Vec3(2, 6 + hy + e, 5), Vec3(8, 6 + hy + e, 5), kCrate));
  EXPECT_FALSE(t.world->isSegmentFree(Vec3(2, 6 + hy - e, 5), Vec3(8, 6 + hy - e, 5), kCrate));
  // Diagonally, free once the gap exceeds the documented margin.
  const double margin = boxSweepMargin(*t.world, kCrate);
  const Vec3 a(3, 6 + hy + margin + e, 3), b(7, 6 + hy + margin + e, 7);
  ASSERT_GT(t.truth.segmentClearance(a, b, kCrate), margin);
  EXPECT_TRUE(t.world->isSegmentFree(a, b, kCrate));
}

TEST(FclWorld, NonFiniteQueriesAreNeverFree) {
  const Twin t = mixedWorld();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(t.world->isFree(Vec3(nan, 1, 1), kBall));
  EXPECT_FALSE(t.world->isSegmentFree(Vec3(9, 9, 9), Vec3(nan, 9, 9), kBall));
  EXPECT_FALSE(
      t.world->isSegmentFree(Vec3(9, 9, 9), Vec3(9, 9, std::numeric_limits<double>::infinity()), kCrate));
}

TEST(FclWorld, ZeroLengthSegmentIsAPointCheck) {
  const Twin t = mixedWorld();
  EXPECT_TRUE(t.world->isSegmentFree(Vec3(9, 9, 9), Vec3(9, 9, 9), kBall));
  EXPECT_FALSE(t.world->isSegmentFree(Vec3(5, 5, 5), Vec3(5, 5, 5), kBall));
  EXPECT_FALSE(t.world->isSegmentFree(Vec3(5, 5, 5), Vec3(5, 5, 5), kCrate));
}

// ---- Distances.

TEST(FclWorld, ClearanceAndNearestObstacleMatchAnalytic) {
  const Twin t = mixedWorld();
  std::mt19937 rng(7);
  for (int i = 0; i < 400; ++i) {
    const Vec3 p = randomPoint(rng);
    const double d = t.truth.pointDistance(p);
    const auto nearest = t.world->nearestObstacle(p);
    ASSERT_TRUE(nearest.has_value());
    if (d > 0.0) {
      EXPECT_NEAR(nearest->distance_m, d, 1e-6) << p.transpose();
      EXPECT_NEAR((nearest->point - p).norm(), nearest->distance_m, 1e-9);
      EXPECT_NEAR(t.truth.pointDistance(nearest->point), 0.0, 1e-6) << "not on a surface";
      EXPECT_NEAR(t.world->clearance(p, kBall), d - kBall.radius_m, 1e-6);
    } else {
      EXPECT_EQ(nearest->distance_m, 0.0);
      EXPECT_EQ(nearest->point, p);
      EXPECT_LE(t.world->clearance(p, kBall), 0.0);
    }
    const double box_truth = t.truth.clearance(p, kCrate);
    const double box_fcl = t.world->clearance(p, kCrate);
    if (box_truth > 1e-6) {
      EXPECT_NEAR(box_fcl, box_truth, 1e-4) << p.transpose();
    } else if (box_truth < -1e-6) {
      EXPECT_LE(box_fcl, 0.0) << p.transpose();
    }
  }
}

TEST(FclWorld, ClearanceIsNegativeInsideObstacles) {
  const Twin t = mixedWorld();
  EXPECT_LT(t.world->clearance(Vec3(5, 5, 5), kBall), 0.0);
  EXPECT_LT(t.world->clearance(Vec3(6.1, 5, 5), kBall), 0.0);
  EXPECT_NEAR(t.world->clearance(Vec3(6.1, 5, 5), kBall), 0.1 - 0.3, 1e-9);
  EXPECT_LE(t.world->clearance(Vec3(5, 5, 5), kCrate), 0.0);
  EXPECT_LT(t.world->clearance(Vec3(6.2, 5, 5), kCrate), 0.0);  // 0.1 m overlap in x
}

TEST(FclWorld, ObstaclesWithinGivesClosestPointOfEachPrimitive) {
  const Twin t = mixedWorld();
  const Vec3 c(4, 3, 4);
  // Distances from c: box (4..6)^3 -> 1 (point (4, 4, 4)); sphere -> sqrt(4+1+4)-1 = 2;
  // cylinder (7, 3) r 0.5 -> 2.5.
  auto within = [&](double r) { return t.world->obstaclesWithin(c, r); };
  EXPECT_TRUE(within(0.99).empty());
  ASSERT_EQ(within(1.5).size(), 1u);
  EXPECT_LT((within(1.5)[0] - Vec3(4, 4, 4)).norm(), 1e-9);
  ASSERT_EQ(within(2.2).size(), 2u);
  EXPECT_LT((within(2.2)[1] - (Vec3(2, 2, 2) + (c - Vec3(2, 2, 2)).normalized())).norm(), 1e-9);
  ASSERT_EQ(within(2.6).size(), 3u);
  EXPECT_LT((within(2.6)[2] - Vec3(6.5, 3, 4)).norm(), 1e-9);
  for (const Vec3& p : within(2.6)) EXPECT_NEAR(t.truth.pointDistance(p), 0.0, 1e-9);
}

// ---- OctoMap and voxels.

std::shared_ptr<octomap::OcTree> sampleTree() {
  auto tree = std::make_shared<octomap::OcTree>(0.1);
  // A single occupied voxel [1.0, 1.1) x [1.0, 1.1) x [1.0, 1.1).
  tree->updateNode(octomap::point3d(1.05f, 1.05f, 1.05f), true);
  // A 2 x 2 x 2 block [2.0, 2.2)^3 that prunes into one leaf.
  for (float x : {2.05f, 2.15f})
    for (float y : {2.05f, 2.15f})
      for (float z : {2.05f, 2.15f}) tree->updateNode(octomap::point3d(x, y, z), true);
  // A voxel observed free: not an obstacle.
  tree->updateNode(octomap::point3d(3.05f, 3.05f, 3.05f), false);
  tree->updateInnerOccupancy();
  tree->prune();
  return tree;
}

TEST(FclWorld, OctreeUsesOccupiedLeavesOnly) {
  auto tree = sampleTree();
  FclWorld world(0.1);
  world.addOctree(tree, "map");
  AnalyticWorld truth;
  truth.addOctree(*tree);
  ASSERT_EQ(truth.size(), 2u);  // the single voxel and the pruned block

  const RobotBody tiny = RobotBody::sphere(0.01);
  EXPECT_FALSE(world.isFree(Vec3(1.05, 1.05, 1.05), tiny));
  EXPECT_FALSE(world.isFree(Vec3(2.15, 2.05, 2.15), tiny));
  EXPECT_TRUE(world.isFree(Vec3(3.05, 3.05, 3.05), tiny)) << "observed-free voxel";
  EXPECT_TRUE(world.isFree(Vec3(5.05, 5.05, 5.05), tiny)) << "unknown space";
  EXPECT_TRUE(world.isFree(Vec3(1.12, 1.05, 1.05), tiny));
  EXPECT_FALSE(world.isFree(Vec3(1.105, 1.05, 1.05), tiny));
  EXPECT_EQ(world.collidingObstacles(Vec3(1.05, 1.05, 1.05), tiny), std::vector<std::string>{"map"});
  EXPECT_FALSE(world.isSegmentFree(Vec3(0.5, 1.05, 1.05), Vec3(1.5, 1.05, 1.05), tiny));
  EXPECT_FALSE(world.isSegmentFree(Vec3(0.5, 1.05, 1.05), Vec3(1.5, 1.05, 1.05),
                                   RobotBody::box(Vec3(0.02, 0.02, 0.02))));

  std::mt19937 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = randomPoint(rng, 0.0, 4.0);
    const double d = truth.pointDistance(p);
    const auto nearest = world.nearestObstacle(p);
    ASSERT_TRUE(nearest.has_value());
    if (d > 0.0) {
      EXPECT_NEAR(nearest->distance_m, d, 1e-6) << p.transpose();
      EXPECT_NEAR(truth.pointDistance(nearest->point), 0.0, 1e-6);
      EXPECT_NEAR(world.clearance(p, kBall), d - kBall.radius_m, 1e-6);
    }
    const double c = truth.clearance(p, kCrate);
    if (c > 1e-6) {
      EXPECT_NEAR(world.clearance(p, kCrate), c, 1e-4);
    }
    if (std::abs(c) > 1e-6) {
      EXPECT_EQ(world.isFree(p, kCrate), c > 0.0) << p.transpose();
    }
  }
}

TEST(FclWorld, OctreeObstaclesWithinAreVoxelCentres) {
  FclWorld world(0.1);
  world.addOctree(sampleTree());
  auto sorted = [](std::vector<Vec3> v) {
    std::sort(v.begin(), v.end(), [](const Vec3& a, const Vec3& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    return v;
  };
  // All eight voxels of the pruned block, though the tree stores one leaf.
  const auto block = sorted(world.obstaclesWithin(Vec3(2.1, 2.1, 2.1), 0.1));
  ASSERT_EQ(block.size(), 8u);
  for (const Vec3& v : block) EXPECT_NEAR((v - Vec3(2.1, 2.1, 2.1)).cwiseAbs().maxCoeff(), 0.05, 1e-6);
  // Only the voxel centres within the radius: the centre at 2.05 is 0.0866 from (2, 2, 2).
  EXPECT_EQ(world.obstaclesWithin(Vec3(2.0, 2.0, 2.0), 0.09).size(), 1u);
  EXPECT_EQ(world.obstaclesWithin(Vec3(1.05, 1.05, 1.05), 0.01).size(), 1u);
  EXPECT_EQ(world.obstaclesWithin(Vec3(1.05, 1.05, 1.05), 2.0).size(), 9u);
  EXPECT_TRUE(world.obstaclesWithin(Vec3(3.05, 3.05, 3.05), 0.5).empty());
}

TEST(FclWorld, EmptyOctreeIsHarmless) {
  FclWorld world(0.1);
  world.addOctree(std::make_shared<octomap::OcTree>(0.1));
  EXPECT_EQ(world.obstacleCount(), 1u);
  EXPECT_TRUE(world.isFree(Vec3::Zero(), kBall));
  EXPECT_FALSE(world.nearestObstacle(Vec3::Zero()).has_value());
  EXPECT_EQ(world.clearance(Vec3::Zero(), kCrate), std::numeric_limits<double>::infinity());
}

TEST(FclWorld, VoxelsFromPoints) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<Vec3> points = {Vec3(0.05, 0.05, 0.05), Vec3(nan, 1, 1),        Vec3(-0.01, 0.05, 0.05),
                                    Vec3(1, inf, 1),        Vec3(0.06, 0.04, 0.02), Vec3(3.33, 2.52, 1.03)};
  FclWorld world(0.1);
  EXPECT_EQ(world.addVoxels(points, 0.1, "cloud"), 2u);
  AnalyticWorld truth;
  truth.addVoxelCloud(points, 0.1);
  ASSERT_EQ(truth.size(), 3u);  // two points share a voxel

  const RobotBody tiny = RobotBody::sphere(0.001);
  EXPECT_FALSE(world.isFree(Vec3(0.095, 0.05, 0.05), tiny));  // voxel [0, 0.1)^3
  EXPECT_TRUE(world.isFree(Vec3(0.105, 0.05, 0.05), tiny));
  EXPECT_FALSE(world.isFree(Vec3(-0.095, 0.05, 0.05), tiny));  // voxel [-0.1, 0) x ...
  EXPECT_FALSE(world.isFree(Vec3(3.35, 2.55, 1.05), tiny));
  EXPECT_EQ(world.collidingObstacles(Vec3(3.35, 2.55, 1.05), tiny), std::vector<std::string>{"cloud"});

  std::mt19937 rng(11);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p = randomPoint(rng, -0.5, 4.0);
    for (const RobotBody& body : {kBall, kCrate}) {
      const double c = truth.clearance(p, body);
      if (std::abs(c) > 1e-6) {
        EXPECT_EQ(world.isFree(p, body), c > 0.0) << p.transpose();
      }
    }
  }
  EXPECT_THROW(world.addVoxels({Vec3(1e7, 0, 0)}, 0.1), std::out_of_range);
  FclWorld all_nan(0.1);
  EXPECT_EQ(all_nan.addVoxels({Vec3(nan, nan, nan)}, 0.1), 1u);
  EXPECT_TRUE(all_nan.isFree(Vec3::Zero(), kBall));
}

// ---- Randomised cross-checks against the oracle.

TEST(FclWorld, RandomisedPointChecksAgreeWithAnalytic) {
  std::mt19937 rng(2024);
  const Twin t = randomWorld(rng, 40);
  int decided_free = 0, decided_hit = 0;
  for (int i = 0; i < 6000; ++i) {
    const Vec3 p = randomPoint(rng);
    std::uniform_real_distribution<double> s(0.05, 1.0);
    const RobotBody body =
        i % 2 ? RobotBody::sphere(0.5 * s(rng)) : RobotBody::box(Vec3(s(rng), s(rng), s(rng)));
    const double c = t.truth.clearance(p, body);
    if (std::abs(c) < 1e-5) continue;  // touching (within GJK tolerance): either answer is fine
    const bool free = t.world->isFree(p, body);
    EXPECT_EQ(free, c > 0.0) << p.transpose() << " clearance " << c;
    (c > 0.0 ? decided_free : decided_hit)++;
  }
  EXPECT_GT(decided_free, 500);
  EXPECT_GT(decided_hit, 500);
}

TEST(FclWorld, RandomisedSegmentChecksAgreeWithDenseAnalyticSampling) {
  std::mt19937 rng(99);
  const Twin t = randomWorld(rng, 40);
  const double step = 1e-3;
  int must_free = 0, must_hit = 0, margin_hits = 0;
  std::uniform_real_distribution<double> len(0.05, 3.0), s(0.05, 1.0);
  for (int i = 0; i < 600; ++i) {
    const Vec3 a = randomPoint(rng);
    const Vec3 b = a + randomPoint(rng, -1.0, 1.0).normalized() * len(rng);
    const RobotBody body =
        i % 2 ? RobotBody::sphere(0.5 * s(rng)) : RobotBody::box(Vec3(s(rng), s(rng), s(rng)));
    const double sampled = t.truth.segmentClearance(a, b, body, step);
    const bool free = t.world->isSegmentFree(a, b, body);
    const double margin = body.shape == RobotBody::Shape::Sphere ? 1e-5 : boxSweepMargin(*t.world, body);
    if (sampled < -1e-7) {
      // Some sampled pose collides: the sweep must never call this free.
      EXPECT_FALSE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_hit;
    } else if (sampled > 0.5 * step + margin) {
      // Clearance is 1-Lipschitz, so the whole segment clears by more than the margin.
      EXPECT_TRUE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_free;
    } else if (!free) {
      ++margin_hits;  // conservative answer within the margin: allowed
    }
  }
  EXPECT_GT(must_free, 100);
  EXPECT_GT(must_hit, 100);
  std::printf("segments: %d must be free, %d must hit, %d conservative within the margin\n", must_free,
              must_hit, margin_hits);
}

// Segments moved until they just graze an obstacle (clearance within a few mm of zero, both
// signs): the region where a sweep approximation would fail first.
TEST(FclWorld, GrazingSegmentsAreNeverCalledFreeWhenTheyTouch) {
  std::mt19937 rng(31);
  const Twin t = randomWorld(rng, 20);
  const double step = 1e-3;
  std::uniform_real_distribution<double> len(0.2, 2.0), s(0.05, 1.0), target(-0.004, 0.004);
  int grazing = 0, must_hit = 0, must_free = 0;
  for (int i = 0; i < 300; ++i) {
    Vec3 a = randomPoint(rng, 1.0, 9.0);
    Vec3 b = a + randomPoint(rng, -1.0, 1.0).normalized() * len(rng);
    const RobotBody body =
        i % 2 ? RobotBody::sphere(0.5 * s(rng)) : RobotBody::box(Vec3(s(rng), s(rng), s(rng)));
    const double margin = body.shape == RobotBody::Shape::Sphere ? 1e-5 : boxSweepMargin(*t.world, body);
    const double goal = target(rng) + (i % 4 == 0 ? margin : 0.0);
    for (int iter = 0; iter < 4; ++iter) {
      const auto check = t.truth.checkPath({a, b}, body, step);
      if (!std::isfinite(check.min_clearance)) break;  // nothing nearby to graze
      const Vec3 towards = t.truth.nearestPoint(check.worst) - check.worst;
      if (towards.norm() < 1e-9) break;  // centre inside an obstacle: leave it
      const Vec3 shift = towards.normalized() * (check.min_clearance - goal);
      a += shift;
      b += shift;
    }
    const double sampled = t.truth.segmentClearance(a, b, body, step);
    if (std::abs(sampled) < 0.01) ++grazing;
    const bool free = t.world->isSegmentFree(a, b, body);
    if (sampled < -1e-7) {
      EXPECT_FALSE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_hit;
    } else if (sampled > 0.5 * step + margin) {
      EXPECT_TRUE(free) << "a " << a.transpose() << " b " << b.transpose() << " clearance " << sampled;
      ++must_free;
    }
  }
  std::printf("grazing: %d within 1 cm, %d must hit, %d must be free\n", grazing, must_hit, must_free);
  EXPECT_GT(grazing, 100);
  EXPECT_GT(must_hit, 50);
}

// Readers share one world from several threads; the broadphase is built by whichever query
// comes first, so this also races the lazy build (run it under MAVPLAN_SANITIZE=thread).
TEST(FclWorld, ConcurrentQueriesAgreeWithSerialOnes) {
  std::mt19937 rng(5);
  const Twin t = randomWorld(rng, 12);
  std::vector<Vec3> points;
  for (int i = 0; i < 300; ++i) points.push_back(randomPoint(rng));
  auto run = [&](std::size_t i) {
    const Vec3& p = points[i];
    const Vec3& q = points[(i + 1) % points.size()];
    const auto nearest = t.world->nearestObstacle(p);
    return std::make_tuple(t.world->isFree(p, kBall), t.world->isSegmentFree(p, q, kCrate),
                           t.world->clearance(p, kCrate), nearest ? nearest->distance_m : -1.0,
                           t.world->obstaclesWithin(p, 1.0).size());
  };
  std::vector<decltype(run(0))> parallel(points.size());
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k)
    threads.emplace_back([&, k] {
      for (std::size_t i = k; i < points.size(); i += 4) parallel[i] = run(i);
    });
  for (auto& th : threads) th.join();
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(parallel[i], run(i)) << i;
}

// ---- OMPL glue.

TEST(OmplCollision, StateRoundTrip) {
  auto world = std::make_shared<FclWorld>();
  Aabb bounds{Vec3(0, 0, 0), Vec3(10, 10, 10)};
  auto si = makeSpaceInformation(bounds, world, kBall);
  ompl::base::State* s = si->allocState();
  fromVec3(Vec3(1.5, 2.5, 3.5), s);
  EXPECT_EQ(toVec3(s), Vec3(1.5, 2.5, 3.5));
  EXPECT_EQ(si->getStateDimension(), 3u);
  const auto& b = si->getStateSpace()->as<ompl::base::RealVectorStateSpace>()->getBounds();
  EXPECT_EQ(b.low, (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(b.high, (std::vector<double>{10, 10, 10}));
  si->freeState(s);
}

TEST(OmplCollision, ValidityNeedsBoundsAndFreeSpace) {
  const Twin t = mixedWorld();
  auto si = makeSpaceInformation(Aabb{Vec3(0, 0, 0), Vec3(10, 10, 10)}, t.world, kBall);
  ompl::base::State* s = si->allocState();
  fromVec3(Vec3(9, 9, 9), s);
  EXPECT_TRUE(si->isValid(s));
  EXPECT_NEAR(si->getStateValidityChecker()->clearance(s), t.world->clearance(Vec3(9, 9, 9), kBall), 1e-12);
  fromVec3(Vec3(5, 5, 5), s);
  EXPECT_FALSE(si->isValid(s));
  fromVec3(Vec3(11, 5, 5), s);
  EXPECT_FALSE(si->isValid(s)) << "out of bounds";
  si->freeState(s);
}

TEST(OmplCollision, MotionValidatorUsesTheSweptVolume) {
  Twin t;
  t.box(Vec3(5, 5, 5), Vec3(0.001, 4, 4));
  const RobotBody body = RobotBody::sphere(0.05);
  auto si = makeSpaceInformation(Aabb{Vec3(0, 0, 0), Vec3(10, 10, 10)}, t.world, body);
  ompl::base::State* a = si->allocState();
  ompl::base::State* b = si->allocState();
  fromVec3(Vec3(4.9, 5, 5), a);
  fromVec3(Vec3(5.1, 5.2, 5.1), b);
  ASSERT_TRUE(si->isValid(a) && si->isValid(b));
  EXPECT_FALSE(si->checkMotion(a, b));
  fromVec3(Vec3(4.9, 8, 8), b);
  EXPECT_TRUE(si->checkMotion(a, b));
  fromVec3(Vec3(4.9, 8, 11), b);
  EXPECT_FALSE(si->checkMotion(a, b)) << "leaves the bounds";
  const auto& mv = si->getMotionValidator();
  EXPECT_EQ(mv->getValidMotionCount(), 1u);
  EXPECT_EQ(mv->getInvalidMotionCount(), 2u);
  si->freeState(a);
  si->freeState(b);
}

TEST(OmplCollision, LastValidStopsJustBeforeTheObstacle) {
  Twin t;
  t.box(Vec3(5, 5, 5), Vec3(0.001, 4, 4));
  const RobotBody body = RobotBody::sphere(0.1);
  auto si = makeSpaceInformation(Aabb{Vec3(0, 0, 0), Vec3(10, 10, 10)}, t.world, body);
  ompl::base::State* a = si->allocState();
  ompl::base::State* b = si->allocState();
  ompl::base::State* last = si->allocState();
  fromVec3(Vec3(2, 5, 5), a);
  fromVec3(Vec3(8, 5, 5), b);
  std::pair<ompl::base::State*, double> last_valid(last, -1.0);
  EXPECT_FALSE(si->getMotionValidator()->checkMotion(a, b, last_valid));
  const double contact = (5 - 0.0005 - 0.1 - 2) / 6.0;  // fraction where the sphere meets the plate
  const double tolerance = t.world->resolution_m() / 4 / 6.0;
  EXPECT_LE(last_valid.second, contact);
  EXPECT_GE(last_valid.second, contact - tolerance - 1e-9);
  EXPECT_LT((toVec3(last) - Vec3(2 + 6 * last_valid.second, 5, 5)).norm(), 1e-9);
  EXPECT_TRUE(t.world->isSegmentFree(Vec3(2, 5, 5), toVec3(last), body));

  // Leaving the bounds: the last valid state is at the boundary; a null state is allowed.
  fromVec3(Vec3(12, 9, 9), b);
  fromVec3(Vec3(6, 9, 9), a);
  std::pair<ompl::base::State*, double> no_state(nullptr, -1.0);
  EXPECT_FALSE(si->getMotionValidator()->checkMotion(a, b, no_state));
  EXPECT_LE(no_state.second, 4.0 / 6.0);
  EXPECT_GE(no_state.second, 4.0 / 6.0 - tolerance - 1e-9);

  // A valid motion leaves last_valid alone.
  fromVec3(Vec3(2, 8, 8), a);
  fromVec3(Vec3(4, 8, 8), b);
  std::pair<ompl::base::State*, double> untouched(nullptr, -1.0);
  EXPECT_TRUE(si->getMotionValidator()->checkMotion(a, b, untouched));
  EXPECT_EQ(untouched.second, -1.0);
  si->freeState(a);
  si->freeState(b);
  si->freeState(last);
}

}  // namespace
}  // namespace mavplan
