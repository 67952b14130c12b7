// Simulator lidar: geometry of the rays against known primitives, the ground, moving
// obstacles, range limits and seeded noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mavplan/sim/lidar.hpp>
#include <string>

namespace {

using namespace mavplan;
using namespace mavplan::sim;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

LidarConfig coarse(double azimuth_deg = 10.0) {
  LidarConfig c;
  c.azimuth_resolution_deg = azimuth_deg;
  c.range_noise_m = 0.0;
  return c;
}

World noGround() {
  World w;
  w.ground = false;
  w.bounds = {Vec3(-20, -20, -20), Vec3(20, 20, 20)};
  return w;
}

Shape box(const Vec3& c, const Vec3& size) {
  Shape s;
  s.type = Shape::Type::Box;
  s.center = c;
  s.size_m = size;
  return s;
}

Pose at(const Vec3& p, double yaw_rad = 0.0) {
  Pose pose;
  pose.position = p;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()));
  return pose;
}

Vec3 toWorld(const Pose& pose, const Eigen::Vector3f& p) {
  return pose.position + pose.orientation * p.cast<double>();
}

TEST(SimLidar, Vlp16GeometryAndRayCount) {
  Lidar full(noGround(), LidarConfig{}, 0);
  EXPECT_EQ(full.azimuthCount(), 1800);
  EXPECT_EQ(full.raysPerScan(), 28800u);
  for (int r = 0; r < 16; ++r) EXPECT_NEAR(full.ringElevationDeg(r), -15.0 + 2.0 * r, 1e-12);
  Lidar c(noGround(), coarse(), 0);
  EXPECT_EQ(c.raysPerScan(), 16u * 36u);
}

TEST(SimLidar, WallAtFiveMetresGivesRangeOverCosElevation) {
  World w = noGround();
  w.static_obstacles.push_back(box(Vec3(5.5, 0, 0), Vec3(1, 100, 100)));  // face at x = 5
  Lidar lidar(w, coarse(), 0);
  const Pose pose = at(Vec3(0, 0, 2));
  const PointCloud cloud = lidar.scan(pose, 1.5);
  EXPECT_DOUBLE_EQ(cloud.stamp_s, 1.5);
  // Facing the wall: the 16 rays of azimuth 0 (y = 0), one per ring.
  std::vector<double> elevations;
  for (const auto& p : cloud.points) {
    if (std::abs(p.y()) > 1e-4) continue;
    const double el = std::atan2(p.z(), p.x());
    elevations.push_back(el / kDeg);
    EXPECT_NEAR(p.norm(), 5.0 / std::cos(el), 2e-4);
    EXPECT_NEAR(p.x(), 5.0, 2e-4);
  }
  ASSERT_EQ(elevations.size(), 16u);
  for (int r = 0; r < 16; ++r) EXPECT_NEAR(elevations[r], -15.0 + 2.0 * r, 1e-3);
  EXPECT_NEAR(cloud.points.front().norm(), 5.0 / std::cos(15.0 * kDeg), 2e-4);  // ring 0: 5.176 m
  // Every return lies on the wall's face.
  for (const auto& p : cloud.points) EXPECT_NEAR(toWorld(pose, p).x(), 5.0, 2e-4);
}

TEST(SimLidar, SensorFrameFollowsThePose) {
  World w = noGround();
  w.static_obstacles.push_back(box(Vec3(5.5, 0, 0), Vec3(1, 100, 100)));
  Lidar lidar(w, coarse(), 0);
  // Yawed 90 degrees left: the wall (world +x) is on the sensor's right (-y).
  const Pose pose = at(Vec3(1, 2, 2), kPi / 2);
  const PointCloud cloud = lidar.scan(pose, 0);
  ASSERT_FALSE(cloud.points.empty());
  bool straight_right = false;
  for (const auto& p : cloud.points) {
    EXPECT_NEAR(toWorld(pose, p).x(), 5.0, 2e-4);
    EXPECT_LT(p.y(), 0.0f);
    if (std::abs(p.x()) < 1e-4 && std::abs(p.z()) < 0.2) {
      straight_right = true;
      EXPECT_NEAR(p.y(), -4.0, 2e-3);
    }
  }
  EXPECT_TRUE(straight_right);
}

TEST(SimLidar, GroundReturnsFromTheLowerRings) {
  World w;  // ground only
  LidarConfig c = coarse();
  c.max_range_m = 30.0;
  Lidar lidar(w, c, 0);
  const PointCloud cloud = lidar.scan(at(Vec3(0, 0, 2)), 0);
  // Rings whose ray meets z = 0 within 30 m: 2 / sin(|el|) <= 30, i.e. -15 ... -5 degrees.
  EXPECT_EQ(cloud.points.size(), 6u * 36u);
  for (const auto& p : cloud.points) {
    EXPECT_NEAR(p.z(), -2.0, 1e-4);
    const double el = std::atan2(p.z(), p.head<2>().norm());
    EXPECT_NEAR(p.norm(), 2.0 / std::sin(-el), 1e-3);
  }
}

TEST(SimLidar, SpheresAndCylindersAreHitOnTheirSurface) {
  World w = noGround();
  Shape sphere;
  sphere.type = Shape::Type::Sphere;
  sphere.center = Vec3(6, 0, 2);
  sphere.radius_m = 1.0;
  Shape cyl;
  cyl.type = Shape::Type::Cylinder;
  cyl.center = Vec3(0, -4, 1);
  cyl.radius_m = 0.5;
  cyl.height_m = 6;
  w.static_obstacles = {sphere, cyl};
  Lidar lidar(w, coarse(2.0), 0);
  const Pose pose = at(Vec3(0, 0, 2));
  const PointCloud cloud = lidar.scan(pose, 0);
  int on_sphere = 0, on_cylinder = 0;
  for (const auto& p : cloud.points) {
    const Vec3 q = toWorld(pose, p);
    if (q.x() > 3) {
      EXPECT_NEAR(signedDistance(sphere, q), 0.0, 2e-3);
      ++on_sphere;
    } else {
      EXPECT_NEAR(signedDistance(cyl, q), 0.0, 2e-3);  // tessellation within 1 mm
      ++on_cylinder;
    }
  }
  EXPECT_GT(on_sphere, 20);
  EXPECT_GT(on_cylinder, 20);
}

TEST(SimLidar, MovingObstaclesAreSeenWhereTheyAre) {
  World w = noGround();
  MovingObstacle m;
  m.shape.type = Shape::Type::Sphere;
  m.shape.radius_m = 0.8;
  m.motion.pattern = Motion::Pattern::Line;
  m.motion.points = {Vec3(5, -6, 2), Vec3(5, 6, 2)};
  m.motion.speed_mps = 2.0;
  w.moving_obstacles.push_back(m);
  Lidar lidar(w, coarse(1.0), 0);
  const Pose pose = at(Vec3(0, 0, 2));
  for (double t : {0.0, 3.0, 4.5, 9.0}) {
    SCOPED_TRACE(t);
    lidar.setTime(t);
    const PointCloud cloud = lidar.scan(pose, t);
    ASSERT_GT(cloud.points.size(), 5u);
    const Shape now = m.at(t);
    for (const auto& p : cloud.points) EXPECT_NEAR(signedDistance(now, toWorld(pose, p)), 0.0, 2e-3);
  }
}

// A full-resolution VLP-16 scan in the example forest with movers: every return lies on the
// surface of something (ground, trunk, mover where it is at the scan's time).
TEST(SimLidar, FullScanInTheForestHitsOnlySurfaces) {
  const World w = loadWorldFile(std::string(MAVPLAN_SOURCE_DIR) + "/config/sim_worlds/forest_moving.yaml", 2);
  LidarConfig c;
  c.range_noise_m = 0.0;
  Lidar lidar(w, c, 0);
  ASSERT_EQ(lidar.raysPerScan(), 28800u);
  const double t = 7.3;
  lidar.setTime(t);
  const Pose pose = at(Vec3(14, 0.5, 2), 0.3);
  const PointCloud cloud = lidar.scan(pose, t);
  ASSERT_GT(cloud.points.size(), 10000u);
  std::size_t on_mover = 0;
  for (const auto& p : cloud.points) {
    const Vec3 q = toWorld(pose, p);
    double d = std::abs(q.z());
    for (const Shape& s : w.static_obstacles) d = std::min(d, std::abs(signedDistance(s, q)));
    double dm = 1e9;
    for (const MovingObstacle& m : w.moving_obstacles)
      dm = std::min(dm, std::abs(signedDistance(m.at(t), q)));
    if (dm < 2e-3) ++on_mover;
    ASSERT_LT(std::min(d, dm), 2e-3) << q.transpose();
    EXPECT_LE(p.norm(), c.max_range_m + 1e-3);
    EXPECT_GE(p.norm(), c.min_range_m - 1e-3);
  }
  EXPECT_GT(on_mover, 50u);  // the ball crossing at x = 15 is 1-2 m away
}

TEST(SimLidar, RangeLimitsAndSeededNoise) {
  World w = noGround();
  w.static_obstacles.push_back(box(Vec3(5.5, 0, 0), Vec3(1, 100, 100)));
  LidarConfig short_range = coarse();
  short_range.max_range_m = 4.0;
  EXPECT_TRUE(Lidar(w, short_range, 0).scan(at(Vec3(0, 0, 2)), 0).points.empty());
  // A small block 5 m ahead, inside a 6 m blind zone: no returns, not even from its back face
  // (the hit inside the blind zone still blocks the ray).
  World block = noGround();
  block.static_obstacles.push_back(box(Vec3(5.5, 0, 2), Vec3(1, 1, 1)));
  LidarConfig blind = coarse(1.0);
  blind.min_range_m = 6.0;
  EXPECT_FALSE(Lidar(block, coarse(1.0), 0).scan(at(Vec3(0, 0, 2)), 0).points.empty());
  EXPECT_TRUE(Lidar(block, blind, 0).scan(at(Vec3(0, 0, 2)), 0).points.empty());

  LidarConfig noisy = coarse(0.5);
  noisy.range_noise_m = 0.05;
  Lidar a(w, noisy, 42), b(w, noisy, 42), c(w, noisy, 43);
  const Pose pose = at(Vec3(0, 0, 2));
  const PointCloud pa = a.scan(pose, 0), pb = b.scan(pose, 0), pc = c.scan(pose, 0);
  ASSERT_EQ(pa.points.size(), pb.points.size());
  double sum = 0, sum_sq = 0;
  bool differs = false;
  for (std::size_t i = 0; i < pa.points.size(); ++i) {
    EXPECT_EQ(pa.points[i], pb.points[i]);
    if (i < pc.points.size()) differs = differs || pa.points[i] != pc.points[i];
    const auto& p = pa.points[i];
    const double el = std::atan2(p.z(), p.head<2>().norm()), az = std::atan2(p.y(), p.x());
    const double truth = 5.0 / (std::cos(el) * std::cos(az));
    sum += p.norm() - truth;
    sum_sq += (p.norm() - truth) * (p.norm() - truth);
  }
  EXPECT_TRUE(differs);
  const double n = double(pa.points.size());
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.05, 0.01);
}

TEST(SimLidar, RejectsBadConfig) {
  LidarConfig c;
  c.azimuth_resolution_deg = 0;
  EXPECT_THROW(Lidar(noGround(), c, 0), std::invalid_argument);
  c = LidarConfig{};
  c.min_range_m = 40;
  EXPECT_THROW(Lidar(noGround(), c, 0), std::invalid_argument);
}

}  // namespace
