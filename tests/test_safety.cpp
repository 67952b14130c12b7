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
#include <string>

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

// A fail-safe escape flown in closed loop as in flight: chooseEscape at every command (15 Hz;
// the executive chooses at 20 Hz), followed by the controller, and a vehicle whose velocity
// follows the command one period late with the simulator's first-order lag (0.25 s). The time until it has
// escapeClearM's clearance (infinity: not within `limit_s`), and the least clearance on the way, checked at
// every command and on the segment flown since the last.
struct EscapeRun {
  double clear_after_s = std::numeric_limits<double>::infinity();
  double least_m = std::numeric_limits<double>::infinity();
  double least_stopping_m = std::numeric_limits<double>::infinity();  // once clear, braking to a hover
  bool touched = false;
};
EscapeRun flyEscape(const ObstacleQuery& world, const RobotBody& body, Vec3 p, const Vec3& velocity,
                    const std::deque<Vec3>& flown, bool by_motion, double limit_s) {
  ControllerConfig controller;  // 2 m/s^2, 2 m/s
  CommandGenerator generator(controller);
  const double dt = 1.0 / controller.command_rate_hz;
  CommandInput cruise;  // up to speed first
  cruise.position = p;
  cruise.target = Vec3(p + velocity.normalized() * 100.0);
  cruise.speed_limit_mps = velocity.norm();
  Vec3 v = Vec3::Zero();
  for (int i = 0; i < 60; ++i) v = generator.compute(cruise, dt).velocity_mps;
  Vec3 sent = v;           // the command on its way
  ExecutiveConfig config;  // fail-safe 0.2 m, escape at 0.5 m/s
  const double alpha = 1.0 - std::exp(-dt / 0.25);
  EscapeRun run;
  for (double t = 0.0; t <= limit_s; t += dt) {
    const double c = world.clearance(p, body);
    if (std::isfinite(run.clear_after_s)) {
      run.least_stopping_m = std::min(run.least_stopping_m, c);
      if (v.norm() < 1e-3 && sent.norm() < 1e-3) break;
    } else {
      run.least_m = std::min(run.least_m, c);
      if (c >= escapeClearM(config)) run.clear_after_s = t;
    }
    CommandInput in;
    in.position = p;
    in.speed_limit_mps = config.escape_speed_mps;
    if (std::isfinite(run.clear_after_s)) {
      // clear: the state machine hovers
    } else if (by_motion) {
      EscapeMotion motion;
      motion.velocity_mps = v;
      motion.speed_mps = config.escape_speed_mps;
      motion.max_speed_mps = controller.max_speed_mps;
      motion.accel_mps2 = controller.max_accel_mps2;
      motion.clear_m = escapeClearM(config);
      motion.fail_safe_m = config.fail_safe_distance_m;
      if (const auto step = chooseEscape(p, &world, flown, body, motion)) {
        in.target = step->target;
        in.speed_limit_mps = step->speed_mps;
      }
    } else {
      in.target = chooseEscape(p, &world, flown, body);
    }
    in.hold = !in.target;
    const Vec3 next_v = v + alpha * (sent - v);
    sent = generator.compute(in, dt).velocity_mps;
    const Vec3 before = p;
    p += 0.5 * (v + next_v) * dt;
    v = next_v;
    run.touched = run.touched || !world.isSegmentFree(before, p, body);
  }
  return run;
}

// The fail-safe caught a vehicle at 1.3 m/s in a gap between two trunks just wide enough for
// its body and margin (lock-step campaign: four flights held 2-3 s, sliding from one trunk to
// the other). Judged by how the vehicle flies them, the escape goes on out of the gap.
TEST(ChooseEscape, OutOfANarrowGapByTheWayTheVehicleFliesNotBackAndForthBetweenItsSides) {
  FclWorld world;
  world.addBox(Vec3(0.4, 1.0, 2), Vec3(0.8, 0.8, 6));   // y in [0.6, 1.4]
  world.addBox(Vec3(0.4, -1.0, 2), Vec3(0.8, 0.8, 6));  // y in [-1.4, -0.6]: a gap 1.2 m wide
  const RobotBody body = RobotBody::sphere(0.3);
  const std::deque<Vec3> flown{Vec3(-2.0, 0, 2), Vec3(-1.0, 0, 2), Vec3(-0.3, -0.1, 2)};
  // Caught 0.15-0.19 m from the lower trunk (inside the fail-safe distance), at the gap's
  // mouth or inside it, at 0.8-1.3 m/s.
  for (double x : {-0.2, 0.0, 0.15})
    for (double speed : {0.8, 1.0, 1.3}) {
      const Vec3 p(x, -0.15, 2.0);
      ASSERT_LT(world.clearance(p, body), 0.2);
      const EscapeRun by_motion = flyEscape(world, body, p, Vec3(speed, 0.05, 0), flown, true, 8.0);
      // Judged by 1 m steps alone, the escape brakes in the gap and goes back and forth across
      // it (1.5-3.3 s here; the new rule 0.9-1.9 s).
      const EscapeRun by_step = flyEscape(world, body, p, Vec3(speed, 0.05, 0), flown, false, 8.0);
      const std::string at = "from x = " + std::to_string(x) + " at " + std::to_string(speed) + " m/s";
      EXPECT_LT(by_motion.clear_after_s, 2.0) << at;
      EXPECT_LT(by_motion.clear_after_s, by_step.clear_after_s) << at;
      EXPECT_FALSE(by_motion.touched) << at;
      EXPECT_GT(by_motion.least_m, 0.0) << at;
      EXPECT_GE(by_motion.least_stopping_m, 0.2) << at;  // the hover after it: no new fail-safe
    }
}

// Keeping the vehicle's own speed is only for a way that stays clear with it, braking once
// clear included: out of a gap with a wall 1.4 m beyond it, the escape must not carry the
// vehicle on into the wall, nor leave it stopped inside the fail-safe distance of it.
TEST(ChooseEscape, TheVehiclesOwnSpeedIsKeptOnlyWhereItCanStillStop) {
  FclWorld world;
  world.addBox(Vec3(0.4, 1.0, 2), Vec3(0.8, 0.8, 6));
  world.addBox(Vec3(0.4, -1.0, 2), Vec3(0.8, 0.8, 6));
  world.addBox(Vec3(2.3, 0.0, 2), Vec3(0.2, 6.0, 6));  // a wall across the way out, x >= 2.2
  const RobotBody body = RobotBody::sphere(0.3);
  const Vec3 p(0.15, -0.15, 2.0);
  const std::deque<Vec3> flown{Vec3(-2.0, 0, 2), Vec3(-1.0, 0, 2), Vec3(-0.2, -0.1, 2)};
  for (double speed : {1.3, 2.0}) {
    const EscapeRun run = flyEscape(world, body, p, Vec3(speed, 0.05, 0), flown, true, 8.0);
    EXPECT_FALSE(run.touched) << speed << " m/s";
    EXPECT_GT(run.least_m, 0.0) << speed << " m/s";
    EXPECT_LT(run.clear_after_s, 5.0) << speed << " m/s";
    // At 1.3 m/s a way out keeps the fail-safe distance while stopping. At 2 m/s none can: the
    // lag alone carries the vehicle 0.74 m and braking 1 m more, so the 1 m rule brakes it
    // (the wall is not touched, but the hover is within 0.2 m of it).
    if (speed < 1.5) EXPECT_GE(run.least_stopping_m, 0.2) << speed << " m/s";
  }
}

// The vehicle's own speed only on a way the simulation kept, and never above the controller's
// top speed; the 1 m rule, and a velocity that is not finite, get the escape speed.
TEST(ChooseEscape, ItsSpeedIsTheEscapeSpeedUnlessASimulatedWayKeepsTheVehiclesOwn) {
  const RobotBody body = RobotBody::sphere(0.3);
  EscapeMotion motion;  // escape 0.5 m/s, top speed 2 m/s
  const std::deque<Vec3> flown{Vec3(-2.0, 0, 2), Vec3(-1.0, 0, 2)};
  FclWorld gap;
  gap.addBox(Vec3(0.4, 1.0, 2), Vec3(0.8, 0.8, 6));
  gap.addBox(Vec3(0.4, -1.0, 2), Vec3(0.8, 0.8, 6));
  motion.velocity_mps = Vec3(2.5, 0, 0);  // faster than the top speed (overshoot, wind)
  const auto fast = chooseEscape(Vec3(0.15, -0.15, 2.0), &gap, flown, body, motion);
  ASSERT_TRUE(fast.has_value());
  EXPECT_GT(fast->speed_mps, 0.5);  // on out of the gap, keeping speed
  EXPECT_LE(fast->speed_mps, 2.0);  // but not above the top speed
  // A tunnel 1.2 m wide and 40 m long, with a roof: no way gets 0.4 m of clearance within the
  // horizon, so the 1 m rule decides, at the escape speed, however fast the vehicle is.
  FclWorld tunnel;
  tunnel.addBox(Vec3(0, 1.0, 2), Vec3(40, 0.8, 6));
  tunnel.addBox(Vec3(0, -1.0, 2), Vec3(40, 0.8, 6));
  tunnel.addBox(Vec3(0, 0, 3.0), Vec3(40, 3.0, 0.8));  // roof: bottom at z = 2.6
  motion.velocity_mps = Vec3(1.5, 0, 0);
  const auto slow = chooseEscape(Vec3(0.0, -0.15, 2.0), &tunnel, flown, body, motion);
  ASSERT_TRUE(slow.has_value());
  EXPECT_DOUBLE_EQ(slow->speed_mps, 0.5);
  motion.velocity_mps = Vec3(std::nan(""), 0, 0);
  const auto unknown = chooseEscape(Vec3(0.15, -0.15, 2.0), &gap, flown, body, motion);
  ASSERT_TRUE(unknown.has_value());
  EXPECT_DOUBLE_EQ(unknown->speed_mps, 0.5);
  EXPECT_TRUE(unknown->target.allFinite());
}

// The way back along the flown path is blocked (a wall right behind): another 1 m step that
// is free, never one into the wall or down toward the (unmapped) ground.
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
