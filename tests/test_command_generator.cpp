// Command generation: speed, acceleration and yaw-rate limits; yaw turns toward travel.
#include <gtest/gtest.h>

#include <cmath>
#include <mavplan/executive/command_generator.hpp>

namespace {

using mavplan::Vec3;
using namespace mavplan::executive;

ControllerConfig config() {
  ControllerConfig c;
  c.max_speed_mps = 2.0;
  c.max_accel_mps2 = 1.0;
  c.max_yaw_rate_rps = 0.5;
  return c;
}

TEST(CommandGenerator, SpeedAndAccelerationLimitsHold) {
  CommandGenerator gen(config());
  const double dt = 1.0 / 15.0;
  Vec3 prev = Vec3::Zero();
  double max_speed = 0.0;
  for (int i = 0; i < 100; ++i) {
    CommandInput in;
    in.position = Vec3::Zero();
    in.target = Vec3(10, 5, 1);
    const auto c = gen.compute(in, dt);
    EXPECT_LE(c.velocity_mps.norm(), 2.0 + 1e-9);
    EXPECT_LE((c.velocity_mps - prev).norm(), 1.0 * dt + 1e-9);
    prev = c.velocity_mps;
    max_speed = std::max(max_speed, c.velocity_mps.norm());
  }
  EXPECT_NEAR(max_speed, 2.0, 1e-6);
  EXPECT_NEAR(prev.normalized().dot(Vec3(10, 5, 1).normalized()), 1.0, 1e-9);
  // Hold: decelerates at the limit, reaching zero.
  for (int i = 0; i < 40; ++i) {
    CommandInput in;
    in.hold = true;
    in.target = Vec3(10, 5, 1);
    const auto c = gen.compute(in, dt);
    EXPECT_LE((c.velocity_mps - prev).norm(), 1.0 * dt + 1e-9);
    prev = c.velocity_mps;
  }
  EXPECT_NEAR(prev.norm(), 0.0, 1e-9);
}

TEST(CommandGenerator, BrakesForTheFinalTarget) {
  CommandGenerator gen(config());
  gen.reset(Vec3(2, 0, 0));
  CommandInput in;
  in.position = Vec3(9.5, 0, 0);
  in.target = Vec3(10, 0, 0);
  in.final_target = true;
  const auto c = gen.compute(in, 1.0);
  EXPECT_LE(c.velocity_mps.norm(), std::sqrt(2.0 * 1.0 * 0.5) + 1e-9);
}

TEST(CommandGenerator, YawRateTurnsTowardTravelWithinItsLimit) {
  CommandGenerator gen(config());
  gen.reset(Vec3(0, 2, 0));
  CommandInput in;
  in.position = Vec3::Zero();
  in.target = Vec3(0, 10, 0);  // travel along +y: heading pi/2
  in.yaw_rad = 0.0;
  auto c = gen.compute(in, 0.1);
  EXPECT_GT(c.yaw_rate_rps, 0.0);  // counter-clockwise, the short way
  EXPECT_LE(std::abs(c.yaw_rate_rps), 0.5 + 1e-12);
  in.yaw_rad = M_PI;  // facing -x: turn clockwise
  c = gen.compute(in, 0.1);
  EXPECT_LT(c.yaw_rate_rps, 0.0);
  in.yaw_rad = M_PI / 2 - 0.01;  // nearly facing travel: small proportional rate
  c = gen.compute(in, 0.1);
  EXPECT_GT(c.yaw_rate_rps, 0.0);
  EXPECT_LT(c.yaw_rate_rps, 0.05);
  // Integrating the yaw rate converges to the travel heading.
  double yaw = -2.5;
  for (int i = 0; i < 300; ++i) {
    in.yaw_rad = yaw;
    yaw = wrapAngle(yaw + gen.compute(in, 1.0 / 15).yaw_rate_rps / 15.0);
  }
  EXPECT_NEAR(wrapAngle(yaw - M_PI / 2), 0.0, 0.02);
  // No travel: no yaw rate.
  CommandGenerator still(config());
  CommandInput hover;
  hover.hold = true;
  EXPECT_EQ(still.compute(hover, 0.1).yaw_rate_rps, 0.0);
}

TEST(CommandGenerator, WrapAngleAndBadConfig) {
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI / 2 - 2 * M_PI), -M_PI / 2, 1e-12);
  ControllerConfig bad = config();
  bad.max_accel_mps2 = 0.0;
  EXPECT_THROW(CommandGenerator{bad}, std::invalid_argument);
  bad = config();
  bad.command_rate_hz = std::nan("");
  EXPECT_THROW(CommandGenerator{bad}, std::invalid_argument);
}

}  // namespace
