// The speed cap no config can switch off (speed_cap.hpp, docs/reliability.md).
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <mavplan/errors.hpp>
#include <mavplan/executive/speed_cap.hpp>

#include <cmath>

namespace {

using namespace mavplan::executive;

// The simulator's defaults (plugins/drone_sim/README.md): VLP-16-like lidar at 10 Hz, 0.25 s lag.
mavplan::SensingLimits simLidar() {
  mavplan::SensingLimits s;
  s.range_m = 30.0;
  s.scan_rate_hz = 10.0;
  s.response_lag_s = 0.25;
  s.max_decel_mps2 = 3.0;
  return s;
}

TEST(SpeedCap, TheCappedVehicleStopsExactlyInsideTheRoomItHasSeen) {
  const ExecutiveConfig c;  // avoid zone 5 m, body 0.3 + margin 0.3, clouds_s 1.5, accel 2
  const SpeedCap cap = safeSpeedCap(c, simLidar(), 5.0);
  EXPECT_DOUBLE_EQ(cap.seen_m, 5.0);
  EXPECT_NEAR(cap.room_m, 5.0 - 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(cap.decel_mps2, 2.0);  // the controller's limit, below the vehicle's 3
  EXPECT_NEAR(cap.reaction_s, 0.1 + 1.0 / 20 + 1.0 / 15 + 0.25, 1e-12);
  const double t = cap.blind_s + cap.reaction_s, v = cap.cap_mps;
  EXPECT_NEAR(v * t + v * v / (2 * cap.decel_mps2), cap.room_m, 1e-9);
  EXPECT_GT(v, 1.5);  // the shipped missions' 1.5 m/s is within it
  EXPECT_LT(v, 2.0);
}

TEST(SpeedCap, AFasterConfigIsLoweredWithAWarningNamingTheKey) {
  ExecutiveConfig c;
  c.controller.max_speed_mps = 10.0;
  c.escape_speed_mps = 0.5;
  const SpeedCap cap = safeSpeedCap(c, simLidar(), 5.0);
  const std::vector<std::string> warnings = applySpeedCap(c, cap);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_CONTAINS(warnings[0], "controller.max_speed_mps 10.00 m/s lowered to the safe speed");
  EXPECT_CONTAINS(warnings[0], "docs/reliability.md");
  EXPECT_DOUBLE_EQ(c.controller.max_speed_mps, cap.cap_mps);
  EXPECT_DOUBLE_EQ(c.escape_speed_mps, 0.5);  // slower already: untouched
}

TEST(SpeedCap, AShortSightedSensorLimitsTheSpeedAndOneThatSeesNothingRefuses) {
  const ExecutiveConfig c;
  mavplan::SensingLimits s = simLidar();
  s.range_m = 2.0;
  EXPECT_LT(safeSpeedCap(c, s, 5.0).cap_mps, safeSpeedCap(c, simLidar(), 5.0).cap_mps);
  s.range_m = 0.1;  // less than the body and margin
  try {
    safeSpeedCap(c, s, 5.0);
    FAIL() << "no error";
  } catch (const mavplan::ConfigError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "no speed is safe: the vehicle sees 0.10 m");
  }
}

TEST(SpeedCap, ScansSlowerThanTheCloudTimeoutRefuseAndAMatchingTimeoutFliesSlowly) {
  ExecutiveConfig c;
  mavplan::SensingLimits s = simLidar();
  s.scan_rate_hz = 0.1;
  try {
    safeSpeedCap(c, s, 5.0);
    FAIL() << "no error";
  } catch (const mavplan::ConfigError& e) {
    EXPECT_CONTAINS(std::string(e.what()), "the sensor scans every 10.00 s but timeouts.clouds_s is 1.50 s");
  }
  c.cloud_timeout_s = 10.0;
  const SpeedCap slow = safeSpeedCap(c, s, 5.0);
  EXPECT_LT(slow.cap_mps, 0.5);
  EXPECT_GT(slow.cap_mps, 0.1);
}

TEST(SpeedCap, UnknownSensingFallsBackToTheConfigsWorstCase) {
  const ExecutiveConfig c;
  const SpeedCap cap = safeSpeedCap(c, mavplan::SensingLimits{}, std::numeric_limits<double>::infinity());
  EXPECT_DOUBLE_EQ(cap.seen_m, c.estimator.obs_avoid_distance_m);  // the avoid zone bounds it
  EXPECT_DOUBLE_EQ(cap.blind_s, c.cloud_timeout_s);
  EXPECT_GT(cap.cap_mps, 0.1);
}

TEST(SpeedCap, KeepingOnFlyingWhileReplanningMustStopBeforeTheConflict) {
  ExecutiveConfig c;
  c.keep_flying_while_replanning = true;
  c.keep_flying_min_distance_m = 0.5;
  const SpeedCap cap = safeSpeedCap(c, simLidar(), 5.0);
  const double t = cap.reaction_s, v = cap.cap_mps;
  EXPECT_NEAR(v * t + v * v / (2 * cap.decel_mps2), 0.5, 1e-9);
}

TEST(SpeedCap, AVehicleAllowedToFlyBlindForMinutesIsRefused) {
  ExecutiveConfig c;
  c.cloud_timeout_s = 600.0;  // a vehicle allowed to fly blind for ten minutes
  EXPECT_THROW(safeSpeedCap(c, simLidar(), 5.0), mavplan::ConfigError);
}

}  // namespace
