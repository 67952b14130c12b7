// Faults injected by the simulator (FaultConfig; docs/reliability.md's fault table): each
// flight is checked for what the executive must do: hover when odometry or clouds go stale,
// land (or hand over to the emergency) when they stay lost, resume when they are back, and never
// collide because it acted on stale data. Each row also prints `FAULTROW|...` for the table.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <mavplan/errors.hpp>
#include <mavplan/executive/mission.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

namespace {

using namespace mavplan::executive;

// A 24 m line at 2 m with two trunks on it (x = 11), in the simulator at 4x.
std::string mission() {
  // Every test of this file writes these same two files, from parallel processes: whole, then
  // renamed into place, so that none reads the other's half-written copy.
  mavplan::test::writeTestFile("faults/world.yaml",
                               "bounds: {min: [-5, -10, 0], max: [30, 10, 10]}\nground: true\n"
                               "obstacles:\n"
                               "  - {type: cylinder, center: [11, 0.3, 3], radius: 0.3, height: 6}\n"
                               "  - {type: cylinder, center: [11, -0.3, 3], radius: 0.3, height: 6}\n");
  return mavplan::test::writeTestFile(
      "faults/mission.yaml",
      "name: faults\n"
      "drone: {type: mavplan::SimDrone, params: {world_file: world.yaml, real_time_factor: 4}}\n"
      "map: {type: mavplan::RTreeMap}\n"
      "perception: {merge_scans: 3, obs_avoid_distance_m: 5.0, resolution_m: 0.2, "
      "ground: {method: height, height_m: 0.3}}\n"
      "planner: rrtconnect\n"
      "planners: " MAVPLAN_SOURCE_DIR
      "/config/planners.yaml\n"
      "estimator: {replanning_distance_m: 8.0, obs_avoid_distance_m: 5.0, delta_m: 0.6}\n"
      "controller: {max_speed_mps: 1.5, max_accel_mps2: 2.0}\n"
      "timeouts: {mission_s: 120, loss_s: 3}\n"
      "waypoints: [[0, 0, 2], [24, 0, 2]]\n");
}

// Sanitized builds run several times slower: fly those in real time (the watchdogs count clock
// seconds, which would otherwise pass faster than the build can keep up with).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
const std::optional<double> kSpeed = 1.0;
#else
const std::optional<double> kSpeed;
#endif

constexpr double kFaultAt = 3.0;  // s after take-off
// How late after its timeout the hover may come: three command periods, or a second in a
// sanitized build (several times slower, and its cloud processing lags the clock).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr double kHoverSlack_s = 1.0;
#else
constexpr double kHoverSlack_s = 3.0 / 15.0;
#endif

struct Flight {
  MissionResult r;
  double fault_s = 0.0;                   // clock time the fault began
  std::optional<double> hover_after_s;    // first hover command after it, from it
  std::optional<double> stopped_after_s;  // first zero velocity command after it
  bool resumed = false;                   // moving again after that hover
  std::string row;
};

Flight fly(const std::string& name, const std::vector<std::pair<std::string, double>>& faults,
           const std::string& on_loss = "land") {
  MissionSpec spec = loadMission(mission());
  for (const auto& [key, value] : faults) {
    if (key == "fault_cloud_spurious_points")
      spec.drone_params.set(key, static_cast<std::int64_t>(value));
    else
      spec.drone_params.set(key, value);
  }
  spec.executive.on_persistent_loss = on_loss;
  MissionOptions options;
  options.seed = 3;
  options.speed = kSpeed;
  Flight f;
  f.r = runMission(spec, options);
  f.fault_s = f.r.run.takeoff_s + kFaultAt;
  for (const CommandSample& c : f.r.run.commands) {
    if (c.t_s < f.fault_s) continue;
    if (!f.hover_after_s && c.hold) f.hover_after_s = c.t_s - f.fault_s;
    if (f.hover_after_s && !f.stopped_after_s && c.command.velocity_mps.norm() == 0.0)
      f.stopped_after_s = c.t_s - f.fault_s;
    if (f.stopped_after_s && !c.hold && c.command.velocity_mps.norm() > 0.1) f.resumed = true;
  }
  char hover[64] = "never";
  if (f.hover_after_s)
    std::snprintf(hover, sizeof hover, "%.3f s (stopped %.2f s)", *f.hover_after_s,
                  f.stopped_after_s ? *f.stopped_after_s : std::nan(""));
  f.row = "FAULTROW|" + name + "|" + hover + "|" + (f.resumed ? "resumed" : "did not resume") + "|" +
          f.r.final_state + (f.r.reason.empty() ? "" : ": " + f.r.reason) + "|" +
          std::to_string(f.r.collisions) + " collisions, min clearance " +
          std::to_string(f.r.min_clearance_m) + " m";
  for (const auto& c : f.r.contacts)
    f.row += "; contact t " + std::to_string(c.t_s) + " with " + c.obstacle + " at " +
             std::to_string(c.position.x()) + " " + std::to_string(c.position.y()) + " " +
             std::to_string(c.position.z());
  std::cout << f.row << "\n";
  for (const auto& e : f.r.run.events)
    if (e.type == "watchdog" || e.type == "state")
      std::cout << "  " << e.t_s << " " << e.type << " " << e.detail << "\n";
  return f;
}

// The watchdog fires after its timeout, and the command thread hovers within one period of it;
// a generous bound (3 periods) so a loaded machine cannot fail the test, the measured times go
// to the fault table.
void expectHoverAfter(const Flight& f, double timeout_s) {
  ASSERT_TRUE(f.hover_after_s) << f.row;
  EXPECT_LE(*f.hover_after_s, timeout_s + kHoverSlack_s) << f.row;
}

TEST(Faults, AnOdometryDropoutHoversThenResumes) {
  const Flight f = fly("odometry dropout 2 s",
                       {{"fault_odometry_dropout_at_s", kFaultAt}, {"fault_odometry_dropout_s", 2.0}});
  expectHoverAfter(f, 0.5);
  EXPECT_TRUE(f.resumed);
  EXPECT_TRUE(f.r.reached_goal) << f.row;
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, OdometryLostForGoodLandsAfterTheLossTimeout) {
  const Flight f = fly("odometry lost for good", {{"fault_odometry_dropout_at_s", kFaultAt}});
  expectHoverAfter(f, 0.5);
  EXPECT_EQ(f.r.final_state, "failed");
  EXPECT_CONTAINS(f.r.reason, "stale_odometry for");
  EXPECT_CONTAINS(f.r.reason, "landing");
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, OdometryLostForGoodWithEmergencyConfiguredHandsOverToTheEmergency) {
  const Flight f = fly("odometry lost, on_persistent_loss: emergency",
                       {{"fault_odometry_dropout_at_s", kFaultAt}}, "emergency");
  EXPECT_CONTAINS(f.r.reason, "emergency stop");
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, DelayedOdometryWithinTheTimeoutFliesAndBeyondItHovers) {
  const Flight slow =
      fly("odometry 0.2 s late", {{"fault_odometry_delay_at_s", kFaultAt}, {"fault_odometry_delay_s", 0.2}});
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  EXPECT_TRUE(slow.r.reached_goal) << slow.row;  // sanitized, processing adds to the age: stale
#endif
  EXPECT_EQ(slow.r.collisions, 0u);
  const Flight late =
      fly("odometry 1 s late", {{"fault_odometry_delay_at_s", kFaultAt}, {"fault_odometry_delay_s", 1.0}});
  expectHoverAfter(late, 0.5);
  EXPECT_FALSE(late.r.reached_goal);
  EXPECT_EQ(late.r.collisions, 0u);
}

TEST(Faults, AnOdometryJumpIsHoveredOut) {
  const Flight f =
      fly("odometry jumps 2 m", {{"fault_odometry_jump_at_s", kFaultAt}, {"fault_odometry_jump_m", 2.0}});
  ASSERT_TRUE(f.hover_after_s) << f.row;
  EXPECT_LE(*f.hover_after_s, kHoverSlack_s + 0.2) << f.row;  // within a cycle or two of the jump
  EXPECT_TRUE(f.resumed);
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, ACloudDropoutHoversThenResumes) {
  const Flight f =
      fly("cloud dropout 3 s", {{"fault_cloud_dropout_at_s", kFaultAt}, {"fault_cloud_dropout_s", 2.5}});
  expectHoverAfter(f, 1.5);
  EXPECT_TRUE(f.resumed);
  EXPECT_TRUE(f.r.reached_goal) << f.row;
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, ALidarThatFailsMidFlightLandsAfterTheLossTimeout) {
  const Flight f = fly("lidar fails", {{"fault_lidar_fails_at_s", kFaultAt}});
  expectHoverAfter(f, 1.5);
  EXPECT_CONTAINS(f.r.reason, "stale_clouds for");
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, EmptyScansAreABlindSensorNotFreeSpace) {
  const Flight f =
      fly("empty scans 3 s", {{"fault_cloud_empty_at_s", kFaultAt}, {"fault_cloud_empty_s", 2.5}});
  expectHoverAfter(f, 1.5);
  EXPECT_TRUE(f.resumed);
  EXPECT_EQ(f.r.collisions, 0u);
}

TEST(Faults, DelayedNoisyAndHalfNanScansStillFlySafely) {
  for (const auto& [name, faults] :
       std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>>{
           {"clouds 0.3 s late", {{"fault_cloud_delay_at_s", kFaultAt}, {"fault_cloud_delay_s", 0.3}}},
           {"half of every scan NaN", {{"fault_cloud_nan_fraction", 0.5}}},
           {"20 spurious returns per scan", {{"fault_cloud_spurious_points", 20}}}}) {
    const Flight f = fly(name, faults);
    EXPECT_EQ(f.r.collisions, 0u) << f.row;
    EXPECT_TRUE(f.r.reached_goal) << f.row;
  }
}

TEST(Faults, LostCommandsLeaveTheVehicleToItsOwnTimeoutAndTheMissionResumes) {
  const Flight f =
      fly("commands lost 2 s", {{"fault_command_loss_at_s", kFaultAt}, {"fault_command_loss_s", 2.0}});
  EXPECT_TRUE(f.r.reached_goal) << f.row;
  EXPECT_EQ(f.r.collisions, 0u);
}

}  // namespace
