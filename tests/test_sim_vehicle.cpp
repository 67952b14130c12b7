// Simulator vehicle kinematics (lag, limits) and ground-truth collision monitoring.
#include <gtest/gtest.h>

#include <cmath>
#include <mavplan/sim/ground_truth.hpp>
#include <mavplan/sim/vehicle.hpp>

namespace {

using namespace mavplan;
using namespace mavplan::sim;

TEST(SimVehicle, FirstOrderLagReachesSixtyThreePercentAtTau) {
  VehicleConfig c;
  c.time_constant_s = 0.5;
  c.max_accel_mps2 = 100.0;  // not the limit here
  Vehicle v(c);
  for (int i = 0; i < 50; ++i) v.step(0.01, Vec3(2, 0, 0), 0.0);  // 0.5 s
  EXPECT_NEAR(v.state().velocity_mps.x(), 2.0 * (1.0 - std::exp(-1.0)), 1e-9);
  for (int i = 0; i < 450; ++i) v.step(0.01, Vec3(2, 0, 0), 0.0);
  EXPECT_NEAR(v.state().velocity_mps.x(), 2.0, 1e-3);
  EXPECT_NEAR(v.state().velocity_mps.y(), 0.0, 1e-12);
  // The exact discretisation: a coarser step gives the same response.
  Vehicle coarse(c);
  for (int i = 0; i < 5; ++i) coarse.step(0.1, Vec3(2, 0, 0), 0.0);
  Vehicle fine(c);
  for (int i = 0; i < 500; ++i) fine.step(0.001, Vec3(2, 0, 0), 0.0);
  EXPECT_NEAR(coarse.state().velocity_mps.x(), fine.state().velocity_mps.x(), 1e-9);
}

TEST(SimVehicle, AccelerationLimitHolds) {
  VehicleConfig c;
  c.time_constant_s = 0.05;
  c.max_accel_mps2 = 2.0;
  Vehicle v(c);
  Vec3 prev = Vec3::Zero();
  for (int i = 0; i < 100; ++i) {  // 1 s
    v.step(0.01, Vec3(3, 4, 0), 0.0);
    EXPECT_LE((v.state().velocity_mps - prev).norm() / 0.01, 2.0 + 1e-9);
    prev = v.state().velocity_mps;
  }
  EXPECT_NEAR(v.state().velocity_mps.norm(), 2.0, 1e-9);                             // limited all the way
  EXPECT_NEAR(v.state().velocity_mps.x() / v.state().velocity_mps.y(), 0.75, 1e-9);  // along the command
  EXPECT_NEAR(v.state().position.norm(), 1.0, 1e-9);                                 // 0.5 a t^2
}

TEST(SimVehicle, SpeedAndYawRateAreClipped) {
  VehicleConfig c;
  c.time_constant_s = 0.0;  // follows at once, up to the limits
  c.max_accel_mps2 = 1000.0;
  c.max_speed_mps = 5.0;
  c.max_yaw_rate_rps = 1.0;
  Vehicle v(c);
  for (int i = 0; i < 100; ++i) v.step(0.01, Vec3(30, 0, 40), 3.0);
  EXPECT_NEAR(v.state().velocity_mps.norm(), 5.0, 1e-9);
  EXPECT_NEAR(v.state().yaw_rate_rps, 1.0, 1e-12);
  EXPECT_NEAR(v.state().yaw_rad, 1.0 - 0.005, 1e-9);  // first step ramps from 0
  // NaN commands are treated as stop.
  v.step(0.01, Vec3(NAN, 0, 0), NAN);
  EXPECT_TRUE(v.state().velocity_mps.allFinite());
}

World oneBox() {
  World w;
  Shape b;
  b.type = Shape::Type::Box;
  b.center = Vec3(5, 0, 2);
  b.size_m = Vec3(1, 1, 4);
  w.static_obstacles.push_back(b);
  return w;
}

TEST(SimGroundTruth, CountsEntriesAndClearance) {
  CollisionMonitor m(oneBox(), 0.3);
  EXPECT_NEAR(m.update(Vec3(0, 0, 2), 0), 1.7,
              1e-12);  // nearer the ground (2 - 0.3) than the box (4.5 - 0.3)
  EXPECT_EQ(m.truth().collisions, 0u);
  // Fly through the box along x in 5 cm steps.
  double min_c = 1e9;
  for (int i = 0; i <= 200; ++i) {
    min_c = std::min(min_c, m.update(Vec3(0.05 * i, 0, 2), 0));
  }
  EXPECT_EQ(m.truth().collisions, 1u);  // one entry, however long inside
  EXPECT_LE(min_c, 0.0);
  EXPECT_NEAR(m.truth().min_clearance_m, -0.8, 1e-9);  // centre at the box centre: -0.5 - 0.3
  // Out and back in: a second entry.
  m.update(Vec3(3, 0, 2), 0);
  m.update(Vec3(4.4, 0, 2), 0);
  EXPECT_EQ(m.truth().collisions, 2u);
  EXPECT_NEAR(m.truth().clearance_m, -0.2, 1e-9);
}

TEST(SimGroundTruth, GroundAndMovingObstacles) {
  World w;
  MovingObstacle mo;
  mo.shape.type = Shape::Type::Sphere;
  mo.shape.radius_m = 0.5;
  mo.motion.pattern = Motion::Pattern::Line;
  mo.motion.points = {Vec3(0, -5, 2), Vec3(0, 5, 2)};
  mo.motion.speed_mps = 1.0;
  w.moving_obstacles.push_back(mo);
  CollisionMonitor m(w, 0.3);
  const Vec3 hover(0, 0, 2);
  m.update(hover, 0.0);  // the sphere is 5 m away
  EXPECT_EQ(m.truth().collisions, 0u);
  m.update(hover, 5.0);  // it passes through the vehicle
  EXPECT_EQ(m.truth().collisions, 1u);
  EXPECT_NEAR(m.truth().clearance_m, -0.8, 1e-9);
  m.update(hover, 7.0);
  EXPECT_EQ(m.truth().collisions, 1u);
  // The ground: ignored while include_ground is false (take-off), counted otherwise.
  m.update(Vec3(0, 0, 0.1), 7.0, false);
  EXPECT_EQ(m.truth().collisions, 1u);
  m.update(Vec3(0, 0, 0.1), 7.0, true);
  EXPECT_EQ(m.truth().collisions, 2u);
}

}  // namespace
