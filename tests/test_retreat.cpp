// The space-time stage's retreat (space_time.hpp): where no safe place to stand exists ahead, go
// back along the flown trail or into a side pocket, stop there and wait; the stop profile it is
// timed with (speed_profile.hpp: planStopProfile) and the trail it goes back along.
#include <mavplan/executive/mission_settings.hpp>
#include <mavplan/executive/space_time.hpp>
#include <mavplan/executive/speed_profile.hpp>
#include <mavplan/executive/trajectory_estimator.hpp>
#include <mavplan/world.hpp>

#include <gtest/gtest.h>

#include "speed_profile_limits.hpp"

#include <cmath>
#include <deque>
#include <stdexcept>

using mavplan::Path3;
using mavplan::Vec3;
using namespace mavplan::executive;

namespace {
constexpr double kBodyR = 0.3;

MotionConfig retreatMotion(bool on) {
  MotionConfig c;
  c.enabled = true;
  c.space_time_retreat = on;
  return c;
}

SpeedProfileLimits limits() { return testProfileLimits(); }

// A mover of radius r at (x, y, 2) now, moving at v.
MovingObstacle mover(const Vec3& at, const Vec3& v, double r = 0.7) {
  MovingObstacle m;
  m.id = 1;
  m.center = at;
  m.velocity_mps = v;
  m.radius_m = r;
  m.z_min = 0.0;
  m.z_max = 4.0;
  return m;
}

// Smallest body-to-mover gap along the schedule, every 10 ms, from its start to `until_s`.
double minGap(const SpeedProfile& p, const MovingObstacle& m, double until_s) {
  double gap = 1e9;
  for (double t = p.startTime(); t <= until_s; t += 0.01)
    gap = std::min(gap, mavplan::horizontalNorm(p.pointAt(p.arcAt(t)) - m.centerAt(t)) - m.radius_m - kBodyR);
  return gap;
}

// A corridor: walls at |y| >= 1.6 (0.4 m thick) for x in [4, 14].
std::shared_ptr<mavplan::FclWorld> corridor() {
  auto world = std::make_shared<mavplan::FclWorld>();
  world->addBox(Vec3(9, 1.8, 2), Vec3(10, 0.4, 4));
  world->addBox(Vec3(9, -1.8, 2), Vec3(10, 0.4, 4));
  return world;
}

// The vehicle at (6, 0, 2) in the corridor, having come from x = 0; T_online ahead to x = 16.
SpaceTimeInput corridorInput(std::vector<MovingObstacle> movers, const Vec3& velocity = Vec3::Zero()) {
  SpaceTimeInput in;
  in.request.start = Vec3(6, 0, 2);
  for (double x = 6; x <= 16.01; x += 1.0) in.request.target.push_back(Vec3(x, 0, 2));
  in.request.goal = in.request.target.back();
  in.mapped = corridor();
  in.movers = std::move(movers);
  in.now_s = 0.0;
  in.speed_mps = std::max(0.0, velocity.x());
  in.body = mavplan::RobotBody::sphere(kBodyR);
  in.safety_margin_m = 0.3;
  for (double x = 6; x >= -0.01; x -= 0.5) in.behind.push_back(Vec3(x, 0, 2));
  in.velocity_mps = velocity;
  in.known_m = 8.0;
  return in;
}

const Replanner kNoPlanner = [](const ReplanRequest&, const mavplan::ObstacleQueryPtr&) {
  return ReplanOutcome{};
};
}  // namespace

TEST(SpeedProfile, AStopProfileComesToRestAtTheEndAndStaysThere) {
  std::string why;
  const Path3 line{{0, 0, 2}, {4, 0, 2}};
  const auto p = planStopProfile(line, {}, 0.0, 0.0, kBodyR, retreatMotion(true), limits(), &why);
  ASSERT_TRUE(p) << why;
  const auto& s = p->samples();
  EXPECT_NEAR(s.back().s_m, 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.back().v_mps, 0.0);
  EXPECT_NEAR(p->endTime(), 10.0, 0.2);  // and stands there to the end of the search
  for (std::size_t i = 1; i < s.size(); ++i) {
    EXPECT_LE(s[i].v_mps, 1.5 + 1e-9);
    EXPECT_LE(std::abs(s[i].v_mps - s[i - 1].v_mps), (s[i].t_s - s[i - 1].t_s) + 1e-9);
    EXPECT_GE(s[i].s_m, s[i - 1].s_m);
    EXPECT_LE(s[i].s_m, 4.0 + 1e-9);  // never past the end
  }
  // It gets there as a fast stop would (accelerate, cruise, brake: 4 / 1.5 + 1.5 s), not late.
  EXPECT_LT(p->enterTime(4.0), 4.0 / 1.5 + 1.5 + 0.6);
  // Too fast to stop within the path: no standstill at all.
  EXPECT_FALSE(
      planStopProfile({{0, 0, 2}, {0.6, 0, 2}}, {}, 0.0, 1.5, kBodyR, retreatMotion(true), limits()));
}

TEST(SpaceTime, WithNoSafePlaceAheadTheVehicleRetreatsToASidePocketAndWaits) {
  // A mover coming down the corridor at 1 m/s, 4 m ahead: nothing ahead of the vehicle is clear
  // of it for good, and nothing can pass it in a 3 m corridor.
  const MovingObstacle m = mover(Vec3(10, 0, 2), Vec3(-1, 0, 0));
  const SpaceTimeInput in = corridorInput({m});
  const ReplanOutcome off = spaceTimeReplan(kNoPlanner, in, retreatMotion(false), limits(), false);
  EXPECT_FALSE(off.solved);
  EXPECT_NE(off.message.find("no safe place to stand"), std::string::npos) << off.message;

  const ReplanOutcome on = spaceTimeReplan(kNoPlanner, in, retreatMotion(true), limits(), false);
  ASSERT_TRUE(on.solved) << on.message;
  EXPECT_TRUE(on.retreat);
  ASSERT_TRUE(on.profile);
  EXPECT_NE(on.solved_by.find("side pocket"), std::string::npos) << on.solved_by;
  const SpeedProfile& p = *on.profile;
  const Vec3 wait = p.path().back();
  EXPECT_GE(std::abs(wait.y()), 2.0) << "out of the corridor, off the mover's line";
  EXPECT_LT(wait.x(), 4.0);
  EXPECT_NEAR(p.samples().back().s_m, p.length(), 1e-9);
  EXPECT_DOUBLE_EQ(p.samples().back().v_mps, 0.0);
  // Clear of the mover by the stage's margin as predicted (a straight line, here true).
  EXPECT_GE(minGap(p, m, p.endTime()), limits().margin_m - 0.05);
  // Free of the walls for the body and its margin, all the way.
  EXPECT_TRUE(freeOfTheMap(p.path(), *in.mapped, in.body, mavplan::inflated(in.body, 0.3)));
  // Flown: to the pocket, back the way it came, on along T_online to its end.
  const std::size_t cusp = firstCusp(on.path);
  ASSERT_LT(cusp, on.path.size());
  EXPECT_NEAR((on.path[cusp] - wait).norm(), 0.0, 1e-9);
  EXPECT_NEAR((on.path.back() - in.request.goal).norm(), 0.0, 1e-9);

  // Without pockets: back along the trail, to a point clear of the mover's sweep for 5 s.
  MotionConfig trail_only = retreatMotion(true);
  trail_only.space_time_pocket_m = 0.0;
  const ReplanOutcome back = spaceTimeReplan(kNoPlanner, in, trail_only, limits(), false);
  ASSERT_TRUE(back.solved) << back.message;
  EXPECT_NE(back.solved_by.find("along the trail"), std::string::npos) << back.solved_by;
  EXPECT_NEAR(back.profile->path().back().y(), 0.0, 1e-9);
  EXPECT_LE(back.profile->path().back().x(), 10.0 - 5.0 - 1.65 + 1e-9);
  EXPECT_GE(minGap(*back.profile, m, back.profile->startTime() + 3.0), limits().margin_m - 0.05);

  // No trail to go back along: as without the retreat.
  SpaceTimeInput no_trail = in;
  no_trail.behind = {in.request.start};
  EXPECT_FALSE(spaceTimeReplan(kNoPlanner, no_trail, retreatMotion(true), limits(), false).solved);
}

TEST(SpaceTime, AWaitAheadThatAHeadOnMoverWalksIntoIsTradedForARetreat) {
  // Open space, a mover coming head-on 7 m ahead: the search, holding it where it is at the
  // horizon, finds a place to stand 1.65 m short of that; the mover walks into it 2 s later.
  const MovingObstacle m = mover(Vec3(13, 0, 2), Vec3(-1, 0, 0));
  SpaceTimeInput in = corridorInput({m});
  in.mapped = std::make_shared<mavplan::FclWorld>();
  const ReplanOutcome wait = spaceTimeReplan(kNoPlanner, in, retreatMotion(false), limits(), false);
  ASSERT_TRUE(wait.solved) << wait.message;
  EXPECT_FALSE(wait.profile->reachesEnd());
  EXPECT_FALSE(wait.retreat);
  const Vec3 stand = wait.profile->pointAt(wait.profile->samples().back().s_m);
  EXPECT_GT(stand.x(), 7.0);
  EXPECT_FALSE(clearToWait(stand, in, retreatMotion(true), limits()));

  const ReplanOutcome back = spaceTimeReplan(kNoPlanner, in, retreatMotion(true), limits(), false);
  ASSERT_TRUE(back.solved) << back.message;
  EXPECT_TRUE(back.retreat);
  const Vec3 there = back.profile->path().back();
  EXPECT_TRUE(clearToWait(there, in, retreatMotion(true), limits()));
  EXPECT_GE(std::abs(there.y()), 2.0) << "a side pocket";
  EXPECT_GE(minGap(*back.profile, m, back.profile->endTime()), limits().margin_m - 0.05);
}

TEST(SpaceTime, AT_onlineThatTurnsBackIsTimedToItsTurn) {
  // A retreat being flown: T_online goes back to x = 3, turns, and comes on.
  SpaceTimeInput in = corridorInput({mover(Vec3(30, 5, 2), Vec3(0, 1, 0))});
  in.request.target = {{6, 0, 2}, {3, 0, 2}, {6, 0, 2}, {16, 0, 2}};
  const ReplanOutcome out = spaceTimeReplan(kNoPlanner, in, retreatMotion(true), limits(), false);
  ASSERT_TRUE(out.solved) << out.message;
  EXPECT_TRUE(out.retreat);
  ASSERT_EQ(out.profile->path().size(), 2u);
  EXPECT_NEAR((out.profile->path().back() - Vec3(3, 0, 2)).norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(out.profile->samples().back().v_mps, 0.0);
  EXPECT_NEAR(out.profile->samples().back().s_m, 3.0, 1e-9) << "at rest at the turn";
  EXPECT_EQ(out.path, in.request.target);
  // Without retreats the path is timed whole, as before.
  const ReplanOutcome whole = spaceTimeReplan(kNoPlanner, in, retreatMotion(false), limits(), false);
  ASSERT_TRUE(whole.solved) << whole.message;
  EXPECT_FALSE(whole.retreat);
  EXPECT_EQ(whole.profile->path().size(), 4u);
}

TEST(SpaceTime, AVehicleMovingOnBrakesAheadBeforeItsRetreatStarts) {
  // The vehicle flies at 1.5 m/s down the corridor; a mover far down it leaves the braking
  // stretch and the trail clear (the retreat asked for directly).
  SpaceTimeInput in = corridorInput({mover(Vec3(30, 0, 2), Vec3(-0.5, 0, 0))}, Vec3(1.5, 0, 0));
  in.brake_mps2 = 2.0;
  const ReplanOutcome on = retreatReplan(in, retreatMotion(true), limits());
  ASSERT_TRUE(on.solved) << on.message;
  const SpeedProfile& p = *on.profile;
  // The path starts where the vehicle can have stopped (the lag at 1.5 m/s, then braking at the
  // command's 2 m/s²), and its schedule when it can have.
  EXPECT_NEAR(p.path().front().x(), 6.0 + 1.5 * 0.37 + 1.5 * 1.5 / 4.0, 1e-6);
  EXPECT_NEAR(p.startTime(), 0.37 + 0.75, 1e-6);
  EXPECT_NEAR((p.path()[1] - in.request.start).norm(), 0.0, 1e-9);
  EXPECT_LT(p.path().back().x(), 6.0);
  EXPECT_NEAR((on.path.front() - p.path().front()).norm(), 0.0, 1e-9);
  // Moving back along the trail already: no braking stretch, the schedule starts at once.
  in.velocity_mps = Vec3(-1.0, 0, 0);
  const ReplanOutcome along = retreatReplan(in, retreatMotion(true), limits());
  ASSERT_TRUE(along.solved) << along.message;
  EXPECT_NEAR((along.profile->path().front() - in.request.start).norm(), 0.0, 1e-9);
  EXPECT_NEAR(along.profile->samples().front().v_mps, 1.0, 0.1);
  // A mover coming down the corridor 4 m ahead: it is upon the vehicle where it has stopped.
  SpaceTimeInput close = corridorInput({mover(Vec3(10, 0, 2), Vec3(-1, 0, 0))}, Vec3(1.5, 0, 0));
  const ReplanOutcome refused = retreatReplan(close, retreatMotion(true), limits());
  EXPECT_FALSE(refused.solved);
  EXPECT_NE(refused.message.find("retreat: "), std::string::npos) << refused.message;
}

TEST(SpaceTime, TheTrailCutsItsLoops) {
  std::deque<Vec3> trail;
  for (double x = 0; x <= 6.0; x += 0.1) recordTrail(trail, Vec3(x, 0, 2));  // out 6 m
  for (double x = 6; x >= 3.0; x -= 0.1) recordTrail(trail, Vec3(x, 0, 2));  // back 3 m
  for (double y = 0; y <= 1.0; y += 0.1) recordTrail(trail, Vec3(3, y, 2));  // 1 m aside
  ASSERT_GE(trail.size(), 3u);
  for (std::size_t i = 1; i < trail.size(); ++i) EXPECT_GE((trail[i] - trail[i - 1]).norm(), 0.35);
  for (const Vec3& q : trail) EXPECT_LE(q.x(), 3.0 + 0.36) << "the 3 m flown out and back are gone";
  EXPECT_LE((trail.back() - Vec3(3, 1, 2)).norm(), 0.5 + 1e-6);  // within the spacing of p
  EXPECT_NEAR(trail.front().x(), 0.0, 1e-9);
  // Never more than 60 points, the oldest dropped.
  for (double x = 0; x <= 100; x += 0.5) recordTrail(trail, Vec3(x, 50, 2));
  EXPECT_EQ(trail.size(), 60u);
  recordTrail(trail, Vec3(std::nan(""), 0, 2));
  EXPECT_EQ(trail.size(), 60u);
}

TEST(TrajectoryEstimatorConflict, AReplanThatTurnsBackKeepsItsWayBack) {
  mavplan::FclWorld world;
  world.addBox(Vec3(3, 0, 2), Vec3(0.4, 0.4, 4));
  EstimatorConfig config;
  config.body = mavplan::RobotBody::sphere(0.3);
  TrajectoryEstimator est({{0, 0, 2}, {30, 0, 2}}, config);
  const auto u = est.update(Vec3(0, 0, 2), &world);
  ASSERT_TRUE(u.request);
  // Back to x = -2.5, then on; the vehicle has drifted to x = -0.5 meanwhile, nearer a point on
  // the way back than most on the way out.
  const Path3 retreat{{0, 0, 2}, {-2.5, 0, 2}, {0, 0, 2}, u.request->goal};
  EXPECT_EQ(firstCusp(retreat), 1u);
  ASSERT_TRUE(est.applyReplan(u.request->id, retreat, Vec3(-0.5, 0, 2)));
  bool goes_back = false;
  for (const Vec3& q : est.online()) goes_back = goes_back || q.x() < -2.4;
  EXPECT_TRUE(goes_back) << "the retreat was dropped";
  EXPECT_EQ(firstCusp({{0, 0, 2}, {1, 0, 2}, {2, 1, 2}, {3, 1, 2}}), 4u) << "45° turns are no cusps";
  EXPECT_EQ(firstCusp({{0, 0, 2}, {1, 0, 2}, {1, 0, 2}, {0, 0, 2}}), 2u) << "a repeated point is skipped";
}

// While a retreat is flown, its way back (through where the vehicle is now, towards the mover)
// is judged once the vehicle has turned, not before: the avoid zone ends at the turn.
TEST(TrajectoryEstimatorConflict, WithRetreatsTheAvoidZoneEndsWhereTOnlineTurnsBack) {
  mavplan::FclWorld world;
  world.addBox(Vec3(1.2, 0, 2), Vec3(0.4, 0.4, 4));  // on the way on, 1 m ahead
  for (const bool ends_at_cusp : {false, true}) {
    EstimatorConfig config;
    config.avoid_zone_ends_at_cusp = ends_at_cusp;
    TrajectoryEstimator est({{0, 0, 2}, {30, 0, 2}}, config);
    const auto u = est.update(Vec3(0, 0, 2), &world);
    ASSERT_TRUE(u.request);
    ASSERT_TRUE(
        est.applyReplan(u.request->id, {{0, 0, 2}, {-1.5, 0, 2}, {0, 0, 2}, u.request->goal}, Vec3(0, 0, 2)));
    EXPECT_EQ(est.update(Vec3(0, 0, 2), &world).conflict, !ends_at_cusp) << ends_at_cusp;
    // Flown out to the turn: the way on is checked again.
    for (double x = -0.25; x > -1.5; x -= 0.25) est.update(Vec3(x, 0, 2), nullptr);
    EXPECT_TRUE(est.update(Vec3(-1.5, 0, 2), &world).conflict) << ends_at_cusp;
  }
}

TEST(MissionSettings, ARetreatWithoutTheSpaceTimeStageIsRefused) {
  MotionConfig c = retreatMotion(true);
  c.space_time = "off";
  try {
    c.validate();
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("space_time_retreat"), std::string::npos) << e.what();
  }
  c.space_time = "fallback";
  EXPECT_NO_THROW(c.validate());
}
