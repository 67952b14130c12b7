// Defences against planners that misbehave (issue 16): every path checked before use
// (path_check.hpp), solve() turning a plugin's throw or garbage into a failure, hard deadlines
// (deadline.hpp), the replanner falling back and quarantining, the executive flying on.
#include "executive_fakes.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <mavplan/config.hpp>
#include <mavplan/deadline.hpp>
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/replanner.hpp>
#include <mavplan/path_check.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>

#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace {

using mavplan::Aabb;
using mavplan::FclWorld;
using mavplan::Path3;
using mavplan::PathCheck;
using mavplan::PlannerRegistry;
using mavplan::RobotBody;
using mavplan::Vec3;
using namespace mavplan::executive;

std::shared_ptr<FclWorld> wallAt(double x) {
  auto w = std::make_shared<FclWorld>();
  w->addBox(Vec3(x, 0, 2), Vec3(0.4, 2.0, 4));
  return w;
}

// The stock RRT-Connect beside every misbehaving planner of tests/plugins/misbehaving_planners.cpp.
std::shared_ptr<const PlannerRegistry> misbehavingRegistry() {
  static const auto registry = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    std::string text = "plugin_path: [" + std::string(MAVPLAN_TEST_PLUGIN_DIR) +
                       "/misbehaving]\nplanners:\n" + "  rrtconnect: {type: ompl::geometric::RRTConnect}\n";
    for (const char* t : {"Throw", "NanPath", "Straight", "WrongStart", "NoPath", "Fail", "Slow"})
      text += "  " + std::string(t) + ": {type: test::" + t + "Planner}\n";
    return std::make_shared<const PlannerRegistry>(
        PlannerRegistry::fromNode(mavplan::ConfigNode::parse(text)));
  }();
  return registry;
}

// The slow planner's abandoned thread returns after 3 s: wait for it, so it never outlives the
// test process (exiting under a running plugin is what the CLI's std::_Exit avoids).
void waitForAbandonedCalls() {
  for (int i = 0; i < 1000 && mavplan::abandonedCalls() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(mavplan::abandonedCalls(), 0);
}

ReplanRequest acrossTheWall() {
  ReplanRequest r;
  r.id = 1;
  r.start = Vec3(0, 0, 2);
  r.goal = Vec3(6, 0, 2);
  r.target = {r.start, r.goal};
  return r;
}

// ------------------------------------------------------------------ path check

TEST(PathDefect, NamesEachWayAPathCannotBeFlown) {
  const auto world = wallAt(3.0);
  PathCheck check;
  check.map = world.get();
  check.body = RobotBody::sphere(0.3);
  check.start = Vec3(0, 0, 2);
  check.goal = Vec3(0, 4, 2);
  check.bounds = Aabb{Vec3(-1, -1, 0), Vec3(5, 5, 4)};
  EXPECT_EQ(mavplan::pathDefect({Vec3(0, 0, 2), Vec3(0, 4, 2)}, check), "");
  EXPECT_CONTAINS(mavplan::pathDefect({Vec3(0, 0, 2)}, check), "needs at least 2");
  EXPECT_CONTAINS(mavplan::pathDefect({Vec3(0, 0, 2), Vec3(0, std::nan(""), 2), Vec3(0, 4, 2)}, check),
                  "waypoint 1 (0.00 nan 2.00) is not finite");
  EXPECT_CONTAINS(mavplan::pathDefect({Vec3(0, 0, 2), Vec3(0, 2, 9), Vec3(0, 4, 2)}, check),
                  "outside the planning bounds");
  EXPECT_CONTAINS(mavplan::pathDefect({Vec3(1, 0, 2), Vec3(0, 4, 2)}, check), "not at the start");
  EXPECT_CONTAINS(mavplan::pathDefect({Vec3(0, 0, 2), Vec3(1, 4, 2)}, check), "not at the goal");
  check.goal = Vec3(4, 0, 2);
  EXPECT_CONTAINS(mavplan::pathDefect({Vec3(0, 0, 2), Vec3(4, 0, 2)}, check),
                  "segment 0-1 (0.00 0.00 2.00) -> (4.00 0.00 2.00) is not free for the 0.30 m body");
}

// ------------------------------------------------------------------ deadline

TEST(CallWithDeadline, ReturnsTheValueOrTheExceptionOfACallOnTime) {
  EXPECT_EQ(mavplan::callWithDeadline<int>([] { return 7; }, 10.0), std::optional<int>(7));
  EXPECT_THROW(mavplan::callWithDeadline<int>([]() -> int { throw std::runtime_error("x"); }, 10.0),
               std::runtime_error);
}

TEST(CallWithDeadline, AbandonsALateCallAndCountsItUntilItReturns) {
  auto release = std::make_shared<std::atomic<bool>>(false);
  const int before = mavplan::abandonedCalls();
  const std::optional<int> late = mavplan::callWithDeadline<int>(
      [release] {
        while (!release->load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        return 1;
      },
      0.01);
  EXPECT_FALSE(late.has_value());
  EXPECT_EQ(mavplan::abandonedCalls(), before + 1);
  *release = true;
  for (int i = 0; i < 10000 && mavplan::abandonedCalls() != before; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(mavplan::abandonedCalls(), before);
}

// ------------------------------------------------------------------ plan(): solve() checks the planner

mavplan::PlanningProblem wallProblem() {
  mavplan::PlanningProblem p;
  p.world.bounds = Aabb{Vec3(-1, -3, 0), Vec3(7, 3, 4)};
  p.world.obstacles = wallAt(3.0);
  p.robot = RobotBody::sphere(0.3);
  p.start = Vec3(0, 0, 2);
  p.goal = Vec3(6, 0, 2);
  return p;
}

mavplan::PlanResult planWith(const std::string& id) {
  mavplan::PlanRequest request;
  request.planner_id = id;
  request.time_limit_s = 0.5;
  return mavplan::plan(*misbehavingRegistry(), wallProblem(), request);
}

TEST(SolveChecksThePlanner, AThrowIsAFailureNamingIt) {
  const mavplan::PlanResult r = planWith("Throw");
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.status, "planner threw");
  EXPECT_CONTAINS(r.message, "a plugin's own failure");
}

TEST(SolveChecksThePlanner, GarbageIsAnInvalidSolutionNeverASolvedOne) {
  const std::pair<const char*, const char*> cases[] = {{"NanPath", "is not finite"},
                                                       {"Straight", "is not free for the 0.30 m body"},
                                                       {"WrongStart", "not at the start"},
                                                       {"NoPath", "gave no path"}};
  for (const auto& [id, why] : cases) {
    const mavplan::PlanResult r = planWith(id);
    EXPECT_FALSE(r.solved) << id;
    EXPECT_EQ(r.status, "invalid solution") << id;
    EXPECT_CONTAINS(r.message, why);
    EXPECT_TRUE(r.waypoints.empty()) << id;
  }
  EXPECT_TRUE(planWith("rrtconnect").solved);  // the same problem, a planner that behaves
}

TEST(SolveChecksThePlanner, APlannerIgnoringItsTerminationConditionIsStoppedAtTheHardDeadline) {
  mavplan::PlanRequest request;
  request.planner_id = "Slow";  // 3 s against a 0.05 s limit: deadline 0.6 s
  request.time_limit_s = 0.05;
  try {
    mavplan::plan(*misbehavingRegistry(), wallProblem(), request);
    FAIL() << "no error";
  } catch (const mavplan::Error& e) {
    EXPECT_CONTAINS(std::string(e.what()), "planner Slow did not return within its hard deadline (0.60 s");
  }
  waitForAbandonedCalls();
}

// ------------------------------------------------------------------ replanner: fallback, quarantine

TEST(ReplannerDefences, EveryMisbehavingPrimaryFallsBackToAValidPath) {
  const auto world = wallAt(3.0);
  for (const char* id : {"Throw", "NanPath", "Straight", "WrongStart", "NoPath", "Fail"}) {
    ReplannerConfig rc;
    rc.planner_id = id;
    rc.fallback_planner_id = "rrtconnect";
    rc.time_limit_s = 1.0;
    const ReplanRequest request = acrossTheWall();
    const ReplanOutcome out = replanOnSnapshot(misbehavingRegistry(), rc, request, world);
    ASSERT_TRUE(out.solved) << id << ": " << out.message;
    EXPECT_EQ(out.solved_by, "rrtconnect") << id;
    PathCheck check;
    check.map = world.get();
    check.body = mavplan::inflated(rc.body, rc.safety_margin_m);
    check.start = request.start;
    check.goal = request.goal;
    EXPECT_EQ(mavplan::pathDefect(out.path, check), "") << id;

    rc.fallback_planner_id = "";
    const ReplanOutcome alone = replanOnSnapshot(misbehavingRegistry(), rc, request, world);
    EXPECT_FALSE(alone.solved) << id;
    EXPECT_CONTAINS(alone.message, "planner " + std::string(id));
  }
}

TEST(ReplannerDefences, ALatePlannerIsAbandonedAtItsDeadlineAndNotAskedAgain) {
  const auto world = wallAt(3.0);
  ReplannerConfig rc;
  rc.planner_id = "Slow";
  rc.fallback_planner_id = "rrtconnect";
  rc.time_limit_s = 0.5;
  rc.primary_time_limit_s = 0.05;  // the primary's deadline: 0.6 s
  PlannerQuarantine quarantine;
  const ReplanOutcome first =
      replanOnSnapshot(misbehavingRegistry(), rc, acrossTheWall(), world, &quarantine);
  ASSERT_TRUE(first.solved) << first.message;
  EXPECT_EQ(first.solved_by, "rrtconnect");
  EXPECT_GE(first.planner_time_s, 0.6);  // it waited the deadline out, then the fallback ran
  EXPECT_TRUE(quarantine.contains("Slow"));
  rc.fallback_planner_id = "";
  const ReplanOutcome second =
      replanOnSnapshot(misbehavingRegistry(), rc, acrossTheWall(), world, &quarantine);
  EXPECT_FALSE(second.solved);
  EXPECT_CONTAINS(second.message, "planner Slow skipped: it missed its hard deadline earlier");
  waitForAbandonedCalls();
}

// ------------------------------------------------------------------ the executive flies on

ExecutiveConfig flightConfig() {
  ExecutiveConfig c;
  c.estimator.replanning_distance_m = 6.0;
  c.estimator.obs_avoid_distance_m = 4.0;
  c.controller.max_speed_mps = 2.0;
  c.mission_timeout_s = 60.0;
  c.planner_timeout_s = 5.0;
  return c;
}

TEST(ExecutiveDefences, AMissionWhosePlannerAlwaysReturnsGarbageFliesOnTheFallbackWithoutContact) {
  for (const char* id : {"Straight", "Slow"}) {
    auto world = wallAt(6.0);
    auto drone = std::make_shared<mavplan::testing::FakeDrone>(
        std::string(id) == "Slow" ? 2.0 : 8.0, Vec3(0, 0, 0), world);  // Slow waits wall seconds
    auto map = std::make_shared<mavplan::testing::FakeMap>(world);
    ReplannerConfig rc;
    rc.planner_id = id;
    rc.fallback_planner_id = "rrtconnect";
    rc.primary_time_limit_s = 0.05;
    Executive exec(drone, map, {{0, 0, 2}, {12, 0, 2}}, flightConfig(),
                   makeRegistryReplanner(misbehavingRegistry(), rc));
    const ExecutiveResult result = exec.run();
    EXPECT_EQ(result.final_state, ExecState::Done) << id << ": " << result.reason;
    EXPECT_EQ(drone->collisions(), 0u) << id;
    ASSERT_FALSE(result.replans.empty()) << id;
    if (std::string(id) != "Slow") continue;
    // While the late planner was waited for (conflict -> first replan), commands kept flowing:
    // at least half the 15 Hz on the drone's clock (generous: a loaded machine delays wake-ups).
    double conflict_s = -1, replan_s = -1;
    for (const ExecEvent& e : result.events) {
      if (e.type == "conflict" && conflict_s < 0) conflict_s = e.t_s;
      if (e.type == "replan" && replan_s < 0) replan_s = e.t_s;
    }
    ASSERT_GT(replan_s, conflict_s);
    std::size_t sent = 0;
    for (const CommandSample& c : result.commands) sent += c.t_s >= conflict_s && c.t_s <= replan_s;
    EXPECT_GE(sent, 0.5 * 15.0 * (replan_s - conflict_s));
    waitForAbandonedCalls();
  }
}

}  // namespace
