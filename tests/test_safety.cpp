// The executive's pure parts, alone: the escape target and the closing-in test of the safety
// layer (safety.hpp; the watchdog and the braking cap are in test_executive.cpp), and the
// replan accounting (replan_tracker.hpp).
#include <mavplan/executive/command_generator.hpp>
#include <mavplan/executive/replan_tracker.hpp>
#include <mavplan/executive/safety.hpp>
#include <mavplan/world.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mavplan;
using namespace mavplan::executive;

TEST(EscapeTarget, BacksAlongTheFlownPathBentAwayFromTheNearestObstacle) {
  FclWorld world(0.1);
  world.addBox(Vec3(2.0, 0.0, 2.0), Vec3(0.2, 4.0, 4.0));  // a wall ahead, its face at x = 1.9
  const Vec3 p(1.0, 0.0, 2.0);
  const std::deque<Vec3> flown{Vec3(-2, 2, 2), Vec3(-1, 1, 2), Vec3(0.5, 0, 2)};
  const auto target = escapeTarget(p, &world, flown);
  ASSERT_TRUE(target.has_value());
  EXPECT_NEAR((*target - p).norm(), 1.0, 1e-9);  // 1 m out
  // The most recent flown point at least 1 m away is (-1, 1): back toward it, and away from the wall.
  const Vec3 back = (Vec3(-1, 1, 2) - p).normalized();
  EXPECT_GT((*target - p).dot(back), 0.5);
  EXPECT_LT(target->x(), p.x());
}

TEST(EscapeTarget, WithNowhereKnownToGoThereIsNoTarget) {
  const Vec3 p(1.0, 0.0, 2.0);
  EXPECT_FALSE(escapeTarget(p, nullptr, {}).has_value());
  EXPECT_FALSE(escapeTarget(p, nullptr, {Vec3(1.2, 0, 2)}).has_value());  // nothing 1 m back
  FclWorld empty(0.1);
  EXPECT_FALSE(escapeTarget(p, &empty, {}).has_value());
  // Away from the obstacle alone when there is no flown path yet.
  FclWorld world(0.1);
  world.addSphere(Vec3(2.0, 0.0, 2.0), 0.3);
  const auto away = escapeTarget(p, &world, {});
  ASSERT_TRUE(away.has_value());
  EXPECT_NEAR(away->x(), 0.0, 1e-6);
}

TEST(ClosingIn, OnlyWhatTheVehiclesOwnMotionCannotExplainAndOnlyWhenContactIsNear) {
  // 2.0 m -> 1.5 m in 0.1 s: closing at 5 m/s; the vehicle flies at 1 m/s: 4 m/s unexplained.
  EXPECT_TRUE(closingIn(2.0, 1.5, 0.1, 1.0, 0.5));    // 1.5 m < 4 m/s * 0.5 s
  EXPECT_FALSE(closingIn(2.0, 1.5, 0.1, 1.0, 0.3));   // 1.5 m > 4 m/s * 0.3 s: not yet
  EXPECT_FALSE(closingIn(2.0, 1.5, 0.1, 4.9, 10.0));  // the vehicle's own speed explains it
  EXPECT_FALSE(closingIn(1.5, 2.0, 0.1, 0.0, 10.0));  // opening
  EXPECT_FALSE(closingIn(2.0, 1.5, 0.1, 1.0, 0.0));   // disabled
  EXPECT_FALSE(closingIn(2.0, 1.5, 0.0, 1.0, 0.5));   // no time passed
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(closingIn(inf, 1.5, 0.1, 1.0, 0.5));  // nothing mapped before
}

namespace {
ReplanRequest request(std::uint64_t id) {
  ReplanRequest r;
  r.id = id;
  return r;
}
ReplanOutcome solvedOutcome() {
  ReplanOutcome o;
  o.solved = true;
  o.path = {Vec3::Zero(), Vec3::UnitX()};
  o.planner_time_s = 0.004;
  return o;
}
}  // namespace

TEST(ReplanTracker, LatencyRunsFromTheConflictsFirstDetectionThroughFailedAttempts) {
  using WallClock = ReplanTracker::WallClock;
  const WallClock::time_point t0 = WallClock::now();
  const auto at = [&](double s) { return t0 + std::chrono::microseconds(static_cast<long>(s * 1e6)); };
  ReplanTracker tracker;
  EXPECT_FALSE(tracker.inFlight());
  EXPECT_EQ(tracker.inFlightAgeS(at(1.0)), 0.0);

  tracker.posted(request(1), at(0.0));
  EXPECT_TRUE(tracker.isAnswer(1));
  EXPECT_FALSE(tracker.isAnswer(2));
  EXPECT_NEAR(tracker.inFlightAgeS(at(0.25)), 0.25, 1e-6);
  const ReplanRecord& failed = tracker.answered(ReplanOutcome{}, false, 10.0, at(0.1));
  EXPECT_FALSE(failed.solved);
  EXPECT_TRUE(std::isnan(failed.latency_ms));  // no T_online in use: no latency
  EXPECT_FALSE(tracker.inFlight());

  tracker.posted(request(2), at(0.6));  // the retry, same conflict
  const ReplanRecord& applied = tracker.answered(solvedOutcome(), true, 10.7, at(0.7));
  EXPECT_TRUE(applied.solved);
  EXPECT_EQ(applied.id, 2u);
  EXPECT_NEAR(applied.latency_ms, 700.0, 1e-3);          // from the first detection
  EXPECT_NEAR(applied.request_latency_ms, 100.0, 1e-3);  // this request alone
  EXPECT_NEAR(applied.planner_time_ms, 4.0, 1e-9);
  EXPECT_EQ(tracker.applied(), 1u);

  tracker.posted(request(3), at(2.0));  // a new conflict
  EXPECT_NEAR(tracker.answered(solvedOutcome(), true, 12.0, at(2.05)).latency_ms, 50.0, 1e-3);
  EXPECT_EQ(tracker.takeRecords().size(), 3u);
}

TEST(ReplanTracker, OnlyTheLastRecordsKeepTheirPathsWhenAsked) {
  ReplanTracker tracker;
  tracker.keepPathsOfLast(3);
  const auto t0 = ReplanTracker::WallClock::now();
  for (std::uint64_t i = 1; i <= 10; ++i) {
    tracker.posted(request(i), t0);
    tracker.answered(solvedOutcome(), true, 0.0, t0);
  }
  const std::vector<ReplanRecord> records = tracker.takeRecords();
  ASSERT_EQ(records.size(), 10u);
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i].path.empty(), i < 7) << i;
    EXPECT_TRUE(std::isfinite(records[i].latency_ms)) << i;  // the figures stay
  }
}

TEST(ReplanTracker, AConflictThatGoesAwayWithoutAPlanStartsTheNextOneAfresh) {
  using WallClock = ReplanTracker::WallClock;
  const WallClock::time_point t0 = WallClock::now();
  ReplanTracker tracker;
  tracker.posted(request(1), t0);
  EXPECT_EQ(tracker.abandon(), 1u);   // planner timeout
  EXPECT_FALSE(tracker.isAnswer(1));  // its late answer no longer matches
  tracker.posted(request(2), t0 + std::chrono::milliseconds(100));
  tracker.conflictGone();  // ignored: a request is in flight
  tracker.answered(ReplanOutcome{}, false, 0.0, t0 + std::chrono::milliseconds(200));
  tracker.conflictGone();  // the check found T_online free
  tracker.posted(request(3), t0 + std::chrono::milliseconds(1000));
  const ReplanRecord& r = tracker.answered(solvedOutcome(), true, 0.0, t0 + std::chrono::milliseconds(1010));
  EXPECT_NEAR(r.latency_ms, 10.0, 1e-3);
}

namespace {

// The way back along the flown path is blocked (a wall right behind): another 1 m step that
// is free, never one into the wall or down toward the (unmapped) ground.
namespace {
// A fail-safe escape flown in closed loop the way the executive flies it: at every command
// (15 Hz) chooseEscape's point, followed by the controller at the escape speed, the vehicle
// keeping its commands. The time until it has escapeClearM's clearance (infinity: not in
// `limit_s`), and the least clearance on the way.
struct EscapeRun {
  double clear_after_s = std::numeric_limits<double>::infinity();
  double least_m = std::numeric_limits<double>::infinity();
};
EscapeRun flyEscape(const ObstacleQuery& world, const RobotBody& body, Vec3 p, const Vec3& velocity,
                    const std::deque<Vec3>& flown, bool by_motion, double limit_s) {
  ControllerConfig controller;  // 2 m/s^2
  CommandGenerator generator(controller);
  const double dt = 1.0 / controller.command_rate_hz;
  CommandInput cruise;  // up to speed first
  cruise.position = p;
  cruise.target = Vec3(p + velocity.normalized() * 100.0);
  cruise.speed_limit_mps = velocity.norm();
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < 60; ++i) v = generator.compute(cruise, dt).velocity_mps;
  ExecutiveConfig config;  // fail-safe 0.2 m, escape at 0.5 m/s
  EscapeRun run;
  for (double t = 0.0; t <= limit_s; t += dt) {
    const double c = world.clearance(p, body);
    run.least_m = std::min(run.least_m, c);
    if (c >= escapeClearM(config)) {
      run.clear_after_s = t;
      break;
    }
    EscapeMotion motion;
    motion.velocity_mps = v;
    motion.speed_mps = config.escape_speed_mps;
    motion.accel_mps2 = controller.max_accel_mps2;
    motion.clear_m = escapeClearM(config);
    CommandInput in;
    in.position = p;
    in.target = chooseEscape(p, &world, flown, body, by_motion ? &motion : nullptr);
    in.hold = !in.target;
    in.speed_limit_mps =
        in.target && by_motion ? escapeSpeed(motion, (*in.target - p).normalized()) : config.escape_speed_mps;
    const Vec3 next_v = generator.compute(in, dt).velocity_mps;
    p += 0.5 * (v + next_v) * dt;
    v = next_v;
  }
  return run;
}
}  // namespace

// The fail-safe caught a vehicle at 1.3 m/s in a gap between two trunks just wide enough for
// its body and margin (lock-step campaign: four flights held 2-3 s, sliding from one trunk to
// the other). Judged by how the vehicle flies them, the escape goes on out of the gap.
TEST(ChooseEscape, OutOfANarrowGapByTheWayTheVehicleFliesNotBackAndForthBetweenItsSides) {
  FclWorld world;
  world.addBox(Vec3(0.4, 1.0, 2), Vec3(0.8, 0.8, 6));   // y in [0.6, 1.4]
  world.addBox(Vec3(0.4, -1.0, 2), Vec3(0.8, 0.8, 6));  // y in [-1.4, -0.6]: a gap 1.2 m wide
  const RobotBody body = RobotBody::sphere(0.3);
  const Vec3 p(0.15, -0.15, 2.0);  // 0.15 m from the lower trunk: inside the fail-safe distance
  const std::deque<Vec3> flown{Vec3(-2.0, 0, 2), Vec3(-1.0, 0, 2), Vec3(-0.2, -0.1, 2)};
  ASSERT_LT(world.clearance(p, body), 0.2);
  const EscapeRun by_motion = flyEscape(world, body, p, Vec3(1.3, 0.05, 0), flown, true, 5.0);
  EXPECT_LT(by_motion.clear_after_s, 1.2);  // on out of the gap: 1.07 s
  // Judged by 1 m steps alone, the escape braked and went back and forth across the gap: 2.93 s.
  const EscapeRun by_step = flyEscape(world, body, p, Vec3(1.3, 0.05, 0), flown, false, 5.0);
  EXPECT_GT(by_step.clear_after_s, 2.5);
  EXPECT_GT(by_motion.least_m, 0.05);  // never closer than 0.1 m beyond where it started
}

TEST(ChooseEscape, WhenTheWayBackIsBlockedAnotherFreeStepIsTaken) {
  mavplan::FclWorld world;
  world.addBox(mavplan::Vec3(-0.8, 0, 2), mavplan::Vec3(0.4, 6, 6));  // behind: x in [-1, -0.6]
  world.addBox(mavplan::Vec3(0.45, 0, 2), mavplan::Vec3(0.1, 6, 6));  // ahead, 0.1 m from the body
  const mavplan::RobotBody body = mavplan::RobotBody::sphere(0.3);
  const mavplan::Vec3 p(0.0, 0, 2);
  std::deque<mavplan::Vec3> flown{mavplan::Vec3(-2, 0, 2)};  // came through where the wall now is
  const auto q = mavplan::executive::chooseEscape(p, &world, flown, body);
  ASSERT_TRUE(q.has_value());
  EXPECT_TRUE(world.isSegmentFree(p, *q, body) || world.clearance(*q, body) > world.clearance(p, body));
  EXPECT_GE(q->z(), p.z() - 1e-9);
  EXPECT_NEAR((*q - p).norm(), 1.0, 1e-6);
}

}  // namespace
