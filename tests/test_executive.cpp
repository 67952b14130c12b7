// The five-thread executive with test doubles: a kinematic drone on a scaled clock and a map
// that knows the world. Checks the state machine and the watchdog, and that commands keep
// flowing at command_rate_hz (on the drone's clock) while the planner is busy.
#include "executive_fakes.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mavplan/config.hpp>
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/flight_record.hpp>
#include <mavplan/executive/replanner.hpp>
#include <mavplan/registry.hpp>
#include <thread>

namespace {

using mavplan::FclWorld;
using mavplan::Path3;
using mavplan::Vec3;
using mavplan::testing::FakeDrone;
using mavplan::testing::FakeMap;
using namespace mavplan::executive;

constexpr double kSpeed = 8.0;  // clock seconds per wall second

ExecutiveConfig config() {
  ExecutiveConfig c;
  c.estimator.replanning_distance_m = 6.0;
  c.estimator.obs_avoid_distance_m = 4.0;
  c.controller.max_speed_mps = 2.0;
  c.controller.max_accel_mps2 = 2.0;
  c.mission_timeout_s = 60.0;
  c.planner_timeout_s = 5.0;
  return c;
}

std::shared_ptr<FclWorld> wallAt(double x) {
  auto w = std::make_shared<FclWorld>();
  w->addBox(Vec3(x, 0, 2), Vec3(0.4, 2.0, 4));
  return w;
}

// Detours around a thin obstacle on the y = 0 line by 2.5 m sideways.
ReplanOutcome detour(const ReplanRequest& r) {
  ReplanOutcome o;
  o.solved = true;
  const Vec3 side(0, 2.5, 0);
  o.path = {r.start, r.start + side + Vec3(1, 0, 0), r.goal + side - Vec3(1, 0, 0), r.goal};
  o.planner_time_s = 0.001;
  return o;
}

bool hasEvent(const ExecutiveResult& r, const std::string& type, const std::string& text) {
  return std::any_of(r.events.begin(), r.events.end(), [&](const ExecEvent& e) {
    return e.type == type && e.detail.find(text) != std::string::npos;
  });
}

TEST(Executive, FliesAnObstacleFreeLineToTheGoal) {
  auto world = std::make_shared<FclWorld>();
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  int replans = 0;
  Executive exec(drone, map, {{0, 0, 2}, {12, 0, 2}}, config(), [&](const ReplanRequest& r, const auto&) {
    ++replans;
    return detour(r);
  });
  std::vector<Progress> progress;
  exec.setProgressCallback([&](const Progress& p) { progress.push_back(p); });
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Done) << result.reason;
  EXPECT_EQ(replans, 0);
  EXPECT_LT((drone->position() - Vec3(12, 0, 2)).norm(), 1.0);
  EXPECT_GT(result.trajectory.size(), 20u);
  EXPECT_GT(result.commands.size(), 20u);
  EXPECT_GT(result.clouds, 5u);
  ASSERT_FALSE(progress.empty());
  EXPECT_GT(progress.front().distance_to_go_m, progress.back().distance_to_go_m);
  for (const CommandSample& c : result.commands) EXPECT_LE(c.command.velocity_mps.norm(), 2.0 + 1e-9);
}

TEST(Executive, ObstacleOnThePathIsReplannedAroundOnce) {
  auto world = wallAt(6.0);
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  int replans = 0;
  Executive exec(drone, map, {{0, 0, 2}, {14, 0, 2}}, config(), [&](const ReplanRequest& r, const auto&) {
    ++replans;
    return detour(r);
  });
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Done) << result.reason;
  EXPECT_EQ(drone->collisions(), 0u);
  EXPECT_GE(replans, 1);
  ASSERT_FALSE(result.replans.empty());
  EXPECT_TRUE(result.replans.front().solved);
  EXPECT_TRUE(std::isfinite(result.replans.front().latency_ms));
  EXPECT_TRUE(hasEvent(result, "state", "-> replanning"));
  // The conflict names its cause (the wall is in the map; no mover is tracked here).
  EXPECT_TRUE(hasEvent(result, "conflict", "(mapped obstacle at "));
  EXPECT_FALSE(hasEvent(result, "conflict", "predicted mover"));
  // It went around the wall: at the wall's x it was off the line.
  bool passed_aside = false;
  for (const auto& s : result.trajectory)
    if (std::abs(s.position.x() - 6.0) < 0.3) passed_aside = passed_aside || std::abs(s.position.y()) > 1.2;
  EXPECT_TRUE(passed_aside);
}

// With a record sink (mavplan fly) the samples stream to it and the result keeps none of them.
TEST(Executive, StreamsItsRecordToASinkAndKeepsNoneOfIt) {
  auto world = wallAt(6.0);
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/executive_sink";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto record = std::make_shared<StreamingFlightRecord>(dir);
  Executive exec(drone, map, {{0, 0, 2}, {14, 0, 2}}, config(),
                 [&](const ReplanRequest& r, const auto&) { return detour(r); });
  exec.setRecordSink(record);
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Done) << result.reason;
  EXPECT_TRUE(result.trajectory.empty());
  EXPECT_TRUE(result.commands.empty());
  EXPECT_TRUE(result.cycles.empty());
  EXPECT_TRUE(result.events.empty());
  ASSERT_FALSE(result.replans.empty());
  EXPECT_FALSE(result.replans.back().path.empty());  // the last ones keep their paths (the picture)
  const StreamingFlightRecord::Totals t = record->totals();
  EXPECT_GT(t.trajectory_samples, 20u);
  EXPECT_GT(t.commands, 20u);
  EXPECT_GT(t.cycles, 20u);
  EXPECT_GT(t.airborne_commands, 0u);
  EXPECT_GT(t.airborne_distance_m, 14.0);  // the detour is longer than the line
  std::ifstream events(dir + "/events.csv");
  const std::string text((std::istreambuf_iterator<char>(events)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("-> replanning"), std::string::npos);
}

TEST(Executive, CommandsKeepTheirRateWhileThePlannerIsBusy) {
  auto world = wallAt(6.0);
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  ExecutiveConfig c = config();
  std::atomic<double> busy_from{0}, busy_to{0};
  auto clock = drone->clock();
  Executive exec(drone, map, {{0, 0, 2}, {14, 0, 2}}, c, [&](const ReplanRequest& r, const auto&) {
    // A planner that takes 0.5 wall seconds (4 clock seconds at kSpeed), once.
    if (busy_to.load() == 0.0) {
      busy_from = clock->now_s();
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      busy_to = clock->now_s();
    }
    return detour(r);
  });
  const ExecutiveResult result = exec.run();
  ASSERT_EQ(result.final_state, ExecState::Done) << result.reason;
  ASSERT_GT(busy_to.load(), busy_from.load());
  // Commands brake at max_accel first, then stay at zero until the result is in use.
  const double braking_s = c.controller.max_speed_mps / c.controller.max_accel_mps2 + 0.2;
  std::size_t during = 0;
  double max_gap = 0.0, last = -1;
  for (const CommandSample& s : result.commands) {
    if (s.t_s < busy_from + braking_s || s.t_s > busy_to) continue;
    ++during;
    EXPECT_LT(s.command.velocity_mps.norm(), 1e-9) << "the paper: zero velocity while a replan is in flight";
    if (last >= 0) max_gap = std::max(max_gap, s.t_s - last);
    last = s.t_s;
  }
  const double expected = (busy_to - busy_from - braking_s) * c.controller.command_rate_hz;
  EXPECT_GE(during, static_cast<std::size_t>(0.8 * expected)) << "expected about " << expected;
  EXPECT_LE(during, static_cast<std::size_t>(1.2 * expected) + 1);
  // Never paused for the planner (busy for seconds); generous, so a sanitized build on a loaded
  // machine cannot fail it: the rate itself is the count above.
  EXPECT_LT(max_gap, 0.5);
  EXPECT_EQ(drone->collisions(), 0u);
}

TEST(Executive, LosingOdometryMakesItHover) {
  auto world = std::make_shared<FclWorld>();
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  drone->odometry_until_s = 3.0;
  auto map = std::make_shared<FakeMap>(world);
  ExecutiveConfig c = config();
  c.mission_timeout_s = 8.0;
  Executive exec(drone, map, {{0, 0, 2}, {40, 0, 2}}, c,
                 [](const ReplanRequest& r, const auto&) { return detour(r); });
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Failed);
  EXPECT_TRUE(hasEvent(result, "state", "hovering: stale_odometry")) << result.reason;
  ASSERT_FALSE(result.commands.empty());
  // After the watchdog fired (odometry_timeout + braking), every command is zero.
  for (const CommandSample& s : result.commands)
    if (s.t_s > 3.0 + c.odometry_timeout_s + 1.5) {
      EXPECT_LT(s.command.velocity_mps.norm(), 1e-9) << s.t_s;
    }
  // It stopped short of the goal, not far past where odometry was lost.
  EXPECT_LT(drone->position().x(), 8.0);
}

// The replan latency runs from the conflict's first detection to the T_online in use: a failed
// first attempt and the hover before the retry count, the single request's latency does not.
TEST(Executive, ReplanLatencyIncludesFailedAttemptsAndTheirRetryWait) {
  auto world = wallAt(6.0);
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  ExecutiveConfig c = config();
  c.retry_delay_s = 2.0;  // clock seconds: 250 ms of wall time at kSpeed
  c.backoff_after_failures = 0;
  int calls = 0;
  Executive exec(drone, map, {{0, 0, 2}, {14, 0, 2}}, c, [&](const ReplanRequest& r, const auto&) {
    if (++calls == 1) return ReplanOutcome{};  // unsolved
    return detour(r);
  });
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Done) << result.reason;
  ASSERT_GE(result.replans.size(), 2u);
  EXPECT_FALSE(result.replans[0].solved);
  const ReplanRecord& solved = result.replans[1];
  ASSERT_TRUE(solved.solved);
  EXPECT_GE(solved.latency_ms, 1e3 * c.retry_delay_s / kSpeed);
  EXPECT_LT(solved.request_latency_ms, solved.latency_ms);
}

TEST(Executive, APlannerThatAlwaysFailsMakesItHoverNotCrash) {
  auto world = wallAt(6.0);
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  ExecutiveConfig c = config();
  c.max_consecutive_failures = 4;
  int calls = 0;
  Executive exec(drone, map, {{0, 0, 2}, {14, 0, 2}}, c, [&](const ReplanRequest&, const auto&) {
    ++calls;
    ReplanOutcome o;
    o.message = "no path (test double)";
    if (calls == 2) throw std::runtime_error("planner blew up");
    return o;
  });
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Failed);
  EXPECT_EQ(calls, 4);
  EXPECT_EQ(result.planner_failures, 4u);
  EXPECT_TRUE(hasEvent(result, "state", "hovering"));
  EXPECT_TRUE(hasEvent(result, "replan_failed", "planner blew up"));
  EXPECT_EQ(drone->collisions(), 0u);
  EXPECT_LT(drone->position().x(), 6.0 - 0.5);
}

TEST(Executive, ARealPlannerFromARegistryReplansAroundTheWall) {
  auto world = wallAt(6.0);
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  auto registry = std::make_shared<mavplan::PlannerRegistry>(mavplan::PlannerRegistry::fromNode(
      mavplan::ConfigNode::parse("planners: {rrtconnect: {type: ompl::geometric::RRTConnect}}")));
  ReplannerConfig rc;
  rc.planner_id = "rrtconnect";
  Executive exec(drone, map, {{0, 0, 2}, {14, 0, 2}}, config(), makeRegistryReplanner(registry, rc));
  const ExecutiveResult result = exec.run();
  EXPECT_EQ(result.final_state, ExecState::Done) << result.reason;
  EXPECT_EQ(drone->collisions(), 0u);
  ASSERT_FALSE(result.replans.empty());
  EXPECT_TRUE(result.replans.back().solved);
  EXPECT_GT(result.replans.back().planner_time_ms, 0.0);
}

TEST(Replanner, AStartInsideTheMarginHopsOutInsteadOfPlanningWithThePlainBody) {
  auto world = wallAt(2.0);  // its face at x = 1.8
  auto registry = std::make_shared<mavplan::PlannerRegistry>(mavplan::PlannerRegistry::fromNode(
      mavplan::ConfigNode::parse("planners: {rrtconnect: {type: ompl::geometric::RRTConnect}}")));
  ReplannerConfig rc;
  rc.planner_id = "rrtconnect";
  rc.fallback_planner_id = "";
  ReplanRequest request;
  request.id = 1;
  request.start = Vec3(1.45, 0, 2);  // 0.05 m from the plain body's surface: inside the 0.3 m margin
  request.goal = Vec3(-3, 0, 2);
  request.target = {request.start, request.goal};
  mavplan::RobotBody inflated = rc.body;
  inflated.radius_m += rc.safety_margin_m;
  ASSERT_FALSE(world->isFree(request.start, inflated));
  const ReplanOutcome out = replanOnSnapshot(registry, rc, request, world);
  ASSERT_TRUE(out.solved) << out.message;
  ASSERT_GE(out.path.size(), 3u);
  EXPECT_TRUE(out.path.front().isApprox(request.start));
  EXPECT_LE((out.path[1] - request.start).norm(), rc.start_escape_m + 1e-9);
  for (std::size_t i = 1; i < out.path.size(); ++i) EXPECT_TRUE(world->isFree(out.path[i], inflated)) << i;
  // Off: the old behaviour, the whole path planned with the plain body, still solves here.
  rc.start_escape_m = 0.0;
  const ReplanOutcome plain = replanOnSnapshot(registry, rc, request, world);
  ASSERT_TRUE(plain.solved) << plain.message;
  EXPECT_TRUE(plain.path.front().isApprox(request.start));
}

// A wall that can only be passed over: the volume reaches vertical_margin_m above the goal, so
// no replan climbs over it, however high T_online (an earlier T_projected) already went.
TEST(Replanner, ReplansNeverClimbMoreThanTheVerticalMarginAboveTheGoal) {
  auto world = std::make_shared<FclWorld>();
  world->addBox(Vec3(4, 0, 1.5), Vec3(0.4, 30, 3));  // up to z = 3 m, far wider than the volume
  auto registry = std::make_shared<mavplan::PlannerRegistry>(mavplan::PlannerRegistry::fromNode(
      mavplan::ConfigNode::parse("planners: {rrtconnect: {type: ompl::geometric::RRTConnect}}")));
  ReplannerConfig rc;
  rc.planner_id = "rrtconnect";
  rc.fallback_planner_id = "";
  rc.time_limit_s = 0.2;
  ReplanRequest request;
  request.id = 1;
  request.start = Vec3(0, 0, 2);
  request.goal = Vec3(8, 0, 2);
  // T_online from an earlier replan that went up to 3.4 m.
  request.target = {request.start, Vec3(2, 0, 3.4), Vec3(6, 0, 3.4), request.goal};
  const ReplanOutcome blocked = replanOnSnapshot(registry, rc, request, world);
  EXPECT_FALSE(blocked.solved) << "climbed over: the volume followed T_online's points";
  // A margin that reaches over the wall (3 m + body + margin) is the config's choice.
  rc.vertical_margin_m = 2.0;
  const ReplanOutcome over = replanOnSnapshot(registry, rc, request, world);
  ASSERT_TRUE(over.solved) << over.message;
  double top = 0;
  for (const Vec3& p : over.path) top = std::max(top, p.z());
  EXPECT_GT(top, 3.5);
  EXPECT_LE(top, 4.0 + 1e-6);
}

TEST(Replanner, AStartInsideTheMarginButNotItsHalfKeepsHalfTheMargin) {
  auto world = wallAt(2.0);  // its face at x = 1.8
  // A post whose face is 0.4 m from the straight line x = 1.3: the plain body passes it, half
  // the margin (0.3 + 0.15 m) does not.
  world->addBox(Vec3(0.8, 2, 2), Vec3(0.2, 0.2, 4));
  auto registry = std::make_shared<mavplan::PlannerRegistry>(mavplan::PlannerRegistry::fromNode(
      mavplan::ConfigNode::parse("planners: {rrtconnect: {type: ompl::geometric::RRTConnect}}")));
  ReplannerConfig rc;
  rc.planner_id = "rrtconnect";
  rc.fallback_planner_id = "";
  rc.start_escape_m = 0.0;  // no hop: the body choice alone
  ReplanRequest request;
  request.id = 1;
  request.start = Vec3(1.3, 0, 2);  // 0.2 m from the wall's face: inside the margin, outside its half
  request.goal = Vec3(1.3, 4, 2);
  request.target = {request.start, request.goal};
  mavplan::RobotBody half = rc.body;
  half.radius_m += 0.5 * rc.safety_margin_m;
  ASSERT_TRUE(world->isSegmentFree(request.start, request.goal, rc.body));
  ASSERT_FALSE(world->isSegmentFree(request.start, request.goal, half));
  const ReplanOutcome out = replanOnSnapshot(registry, rc, request, world);
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_NEAR(out.margin_m, 0.5 * rc.safety_margin_m, 1e-9);
  for (std::size_t i = 1; i < out.path.size(); ++i)
    EXPECT_TRUE(world->isSegmentFree(out.path[i - 1], out.path[i], half)) << i;
  // Closer than half the margin: the plain body.
  request.start = Vec3(1.4, 0, 2);
  const ReplanOutcome tight = replanOnSnapshot(registry, rc, request, world);
  ASSERT_TRUE(tight.solved) << tight.message;
  EXPECT_NEAR(tight.margin_m, 0.0, 1e-9);
  // Clear of the margin: all of it.
  request.start = Vec3(0.5, -2, 2);
  const ReplanOutcome clear = replanOnSnapshot(registry, rc, request, world);
  ASSERT_TRUE(clear.solved) << clear.message;
  EXPECT_NEAR(clear.margin_m, rc.safety_margin_m, 1e-9);
}

TEST(BrakingSpeedLimit, CapsOnlyTheApproachToTheNearestObstacle) {
  auto world = wallAt(2.0);  // its face at x = 1.8
  const mavplan::RobotBody body = mavplan::RobotBody::sphere(0.3);
  const Vec3 p(1.0, 0, 2);  // 0.5 m from the body's surface
  const double toward = brakingSpeedLimit(p, p + Vec3(1, 0, 0), *world, body, 0.2, 1.0);
  EXPECT_NEAR(toward, std::sqrt(2.0 * 1.0 * (0.5 - 0.2)), 1e-6);  // stops 0.2 m short
  // At 45 degrees the approach is a component of the speed: the cap is higher by 1/cos.
  EXPECT_NEAR(brakingSpeedLimit(p, p + Vec3(1, 1, 0), *world, body, 0.2, 1.0), toward * std::sqrt(2.0), 1e-6);
  EXPECT_TRUE(std::isinf(brakingSpeedLimit(p, p + Vec3(0, 1, 0), *world, body, 0.2, 1.0)));   // along it
  EXPECT_TRUE(std::isinf(brakingSpeedLimit(p, p + Vec3(-1, 0, 0), *world, body, 0.2, 1.0)));  // away
  EXPECT_TRUE(std::isinf(brakingSpeedLimit(p, p + Vec3(1, 0, 0), *world, body, 0.2, 0.0)));   // off
  // At the fail-safe distance: the creeping floor.
  EXPECT_NEAR(brakingSpeedLimit(Vec3(1.3, 0, 2), Vec3(2.3, 0, 2), *world, body, 0.2, 1.0), 0.2, 1e-9);
  // Further out, more room, a higher cap.
  EXPECT_GT(brakingSpeedLimit(Vec3(0, 0, 2), Vec3(1, 0, 2), *world, body, 0.2, 1.0), toward);
}

TEST(Watchdog, VerdictsInOrderOfSeverity) {
  ExecutiveConfig c = config();
  WatchdogInput in;
  in.now_s = 10;
  in.last_odometry_s = 9.9;
  in.last_cloud_s = 9.5;
  EXPECT_EQ(checkWatchdog(in, c), WatchdogVerdict::Ok);
  in.replan_pending = true;
  in.replan_wall_age_s = c.planner_timeout_s + 0.1;
  EXPECT_EQ(checkWatchdog(in, c), WatchdogVerdict::PlannerTimeout);
  in.last_cloud_s = 10 - c.cloud_timeout_s - 0.1;
  EXPECT_EQ(checkWatchdog(in, c), WatchdogVerdict::StaleClouds);
  in.last_odometry_s = 10 - c.odometry_timeout_s - 0.1;
  EXPECT_EQ(checkWatchdog(in, c), WatchdogVerdict::StaleOdometry);
  in.clearance_m = c.fail_safe_distance_m / 2;
  EXPECT_EQ(checkWatchdog(in, c), WatchdogVerdict::FailSafe);
}

TEST(Executive, BadConfigIsRefused) {
  auto world = std::make_shared<FclWorld>();
  ExecutiveConfig c = config();
  c.odometry_rate_hz = 0;
  auto make = [&](const ExecutiveConfig& bad) {
    Executive(std::make_shared<FakeDrone>(1.0), std::make_shared<FakeMap>(world), {{0, 0, 1}, {1, 0, 1}}, bad,
              [](const ReplanRequest& r, const auto&) { return detour(r); });
  };
  EXPECT_THROW(make(c), std::invalid_argument);
  c = config();
  c.clearance_brake_mps2 = -1.0;
  EXPECT_THROW(make(c), std::invalid_argument);
}

}  // namespace

TEST(Executive, LockStepNeedsADroneThatCanBeStepped) {
  auto world = std::make_shared<FclWorld>();
  auto drone = std::make_shared<FakeDrone>(kSpeed, Vec3(0, 0, 0), world);
  auto map = std::make_shared<FakeMap>(world);
  ExecutiveConfig c = config();
  c.lock_step = true;
  const std::string what = mavplan::test::messageOf<std::invalid_argument>([&] {
    Executive(drone, map, {{0, 0, 2}, {12, 0, 2}}, c,
              [](const ReplanRequest& r, const auto&) { return detour(r); });
  });
  EXPECT_CONTAINS(what, "executive.lock_step: this drone cannot be stepped");
}
