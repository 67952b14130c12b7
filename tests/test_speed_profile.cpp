// Space-time replanning: the speed profile along a path against the movers' predictions
// (speed_profile.hpp), and the timed conflict check that flies it (predicted_obstacles.hpp).
#include <mavplan/executive/mover_mask.hpp>
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/space_time.hpp>
#include <mavplan/executive/speed_profile.hpp>

#include <gtest/gtest.h>

#include "speed_profile_limits.hpp"

#include <cmath>
#include <iostream>
#include <limits>

using mavplan::Path3;
using mavplan::Vec3;
using namespace mavplan::executive;

namespace {
constexpr double kBodyR = 0.3;

// Nothing mapped: only the movers block.
class EmptySpace final : public mavplan::ObstacleQuery {
 public:
  bool isFree(const Vec3&, const mavplan::RobotBody&) const override { return true; }
  bool isSegmentFree(const Vec3&, const Vec3&, const mavplan::RobotBody&) const override { return true; }
  double clearance(const Vec3&, const mavplan::RobotBody&) const override { return 1e9; }
  std::optional<mavplan::NearestObstacle> nearestObstacle(const Vec3&) const override { return std::nullopt; }
  std::vector<Vec3> obstaclesWithin(const Vec3&, double) const override { return {}; }
  double resolution_m() const override { return 0.1; }
};

MotionConfig motion() {
  MotionConfig c;
  c.enabled = true;
  return c;
}

SpeedProfileLimits limits() { return testProfileLimits(); }

const Path3 kLine{{0, 0, 2}, {10, 0, 2}};

// A mover crossing the line x = 5 along +y at `speed`, at y = 0 at time t_cross.
MovingObstacle crosser(double t_cross, double speed = 1.0, double radius = 0.5) {
  MovingObstacle m;
  m.id = 1;
  m.stamp_s = 0.0;
  m.center = Vec3(5.0, -speed * t_cross, 2.0);
  m.velocity_mps = Vec3(0.0, speed, 0.0);
  m.radius_m = radius;
  m.z_min = 1.0;
  m.z_max = 3.0;
  return m;
}

// Smallest body-to-mover gap along the schedule, every 10 ms, over the prediction horizon.
double minGap(const SpeedProfile& p, const MovingObstacle& m, double horizon_s) {
  double gap = 1e9;
  for (double t = p.startTime(); t <= std::min(p.endTime(), p.startTime() + horizon_s); t += 0.01) {
    const Vec3 q = p.pointAt(p.arcAt(t));
    gap = std::min(gap, mavplan::horizontalNorm(q - m.centerAt(t)) - m.radius_m - kBodyR);
  }
  return gap;
}

void expectWithinLimits(const SpeedProfile& p, const SpeedProfileLimits& l) {
  const auto& s = p.samples();
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double dt = s[i].t_s - s[i - 1].t_s;
    EXPECT_GT(dt, 0.0);
    EXPECT_LE(s[i].v_mps, l.max_speed_mps + 1e-9);
    EXPECT_GE(s[i].v_mps, 0.0);
    EXPECT_LE(std::abs(s[i].v_mps - s[i - 1].v_mps), l.max_accel_mps2 * dt + 1e-9);
    EXPECT_GE(s[i].s_m, s[i - 1].s_m - 1e-12);
    // Constant acceleration within a step: the distance is the mean speed times the step.
    if (s[i].s_m < p.length() - 1e-9)
      EXPECT_NEAR(s[i].s_m - s[i - 1].s_m, 0.5 * (s[i].v_mps + s[i - 1].v_mps) * dt, 1e-9);
  }
}
}  // namespace

TEST(SpeedProfile, WithoutMoversItFliesTheLineAsFastAsItsLimitsAllow) {
  std::string why;
  const auto p = planSpeedProfile(kLine, {}, 0.0, 0.0, kBodyR, motion(), limits(), &why);
  ASSERT_TRUE(p) << why;
  EXPECT_TRUE(p->reachesEnd());
  EXPECT_DOUBLE_EQ(p->plannedWaitS(), 0.0);
  expectWithinLimits(*p, limits());
  // From rest: 1.5 s to reach 1.5 m/s over 1.125 m, then 8.875 m at 1.5 m/s: 7.42 s.
  EXPECT_NEAR(p->endTime(), 1.5 + 8.875 / 1.5, 0.25);
  EXPECT_NEAR(p->arcAt(p->endTime()), 10.0, 1e-9);
}

TEST(SpeedProfile, ACrossingMoverIsLetPastAndTheVehicleGoesBehindIt) {
  // Unhindered, the vehicle at 1.5 m/s reaches x = 5 at 3.3 s, when the mover that crossed there
  // at 1.5 s is only 1.8 m on: too close for the margin.
  const MovingObstacle m = crosser(1.5);
  std::string why;
  const auto p = planSpeedProfile(kLine, {m}, 0.0, 1.5, kBodyR, motion(), limits(), &why);
  ASSERT_TRUE(p) << why;
  EXPECT_TRUE(p->reachesEnd());
  expectWithinLimits(*p, limits());
  // It keeps the margin from the mover wherever the mover is predicted...
  EXPECT_GE(minGap(*p, m, motion().prediction_horizon_s), limits().margin_m - 0.05);
  // ... by getting to the crossing only after the mover has gone past it.
  EXPECT_GT(p->enterTime(5.0), 3.4);
  EXPECT_GT(p->endTime(), 10.0 / 1.5 + 0.2);  // later than flying straight through
  std::cout << "behind the mover: at the crossing " << p->enterTime(5.0) << " s, at the end " << p->endTime()
            << " s (unhindered " << 10.0 / 1.5 << " s), waits " << p->plannedWaitS() << " s\n";
}

TEST(SpeedProfile, AMoverBlockingThePathPastTheHorizonLeavesTheVehicleStandingClearOfIt) {
  // A slow mover that is still on the line when the predictions end: it is held there.
  MovingObstacle m = crosser(3.0, 0.2, 1.0);
  std::string why;
  const auto p = planSpeedProfile(kLine, {m}, 0.0, 1.0, kBodyR, motion(), limits(), &why);
  ASSERT_TRUE(p) << why;
  EXPECT_FALSE(p->reachesEnd());
  EXPECT_DOUBLE_EQ(p->speedAt(p->endTime() + 1.0), 0.0);
  EXPECT_GT(p->plannedWaitS(), 1.0);
  expectWithinLimits(*p, limits());
  const Vec3 stand = p->pointAt(p->arcAt(p->endTime()));
  EXPECT_LT(stand.x(), 5.0 - m.radius_m - kBodyR - limits().margin_m + 1e-9);
  EXPECT_GT(stand.x(), 1.0);  // as far along as it safely gets, not back at the start
  // A point it waits at is its own for good; one it never reaches, never.
  EXPECT_EQ(p->leaveTime(p->arcAt(p->endTime())), std::numeric_limits<double>::infinity());
  EXPECT_EQ(p->enterTime(9.0), std::numeric_limits<double>::infinity());
}

TEST(SpeedProfile, AStartInsideAMoversReachIsRefusedWithTheReason) {
  MovingObstacle m = crosser(0.5);
  m.center = Vec3(0.5, -0.3, 2.0);
  std::string why;
  EXPECT_FALSE(planSpeedProfile(kLine, {m}, 0.0, 0.0, kBodyR, motion(), limits(), &why));
  EXPECT_NE(why.find("no safe place to stand"), std::string::npos) << why;
  EXPECT_FALSE(planSpeedProfile({{0, 0, 2}}, {}, 0.0, 0.0, kBodyR, motion(), limits(), &why));
  EXPECT_NE(why.find("fewer than two points"), std::string::npos) << why;
  SpeedProfileLimits bad = limits();
  bad.max_accel_mps2 = 0.0;
  EXPECT_FALSE(planSpeedProfile(kLine, {}, 0.0, 0.0, kBodyR, motion(), bad, &why));
  EXPECT_NE(why.find("must be positive"), std::string::npos) << why;
}

TEST(SpeedProfile, AMoverAboveThePathDoesNotStopIt) {
  MovingObstacle m = crosser(3.0);
  m.z_min = 4.0, m.z_max = 5.0;  // 2 m above the path: body 0.3 + margin 0.6 clear
  const auto p = planSpeedProfile(kLine, {m}, 0.0, 1.5, kBodyR, motion(), limits());
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->endTime(), 10.0 / 1.5, 0.25);
}

TEST(SpeedProfile, TheScheduleAnswersWhereAndWhenConsistently) {
  const MovingObstacle m = crosser(3.0);
  const auto p =
      planSpeedProfile({{0, 0, 2}, {5, 0, 2}, {5, 5, 2}}, {m}, 10.0, 0.5, kBodyR, motion(), limits());
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->startTime(), 10.0);
  for (double s = 0.0; s <= p->length(); s += 0.37) {
    const double enter = p->enterTime(s), leave = p->leaveTime(s);
    EXPECT_LE(enter, leave + 1e-9);
    EXPECT_NEAR(p->arcAt(enter), s, 0.02) << s;
    double off = 1.0;
    EXPECT_NEAR(p->project(p->pointAt(s), &off), s, 1e-9);
    EXPECT_NEAR(off, 0.0, 1e-12);
  }
  EXPECT_NEAR(p->pointAt(7.0).y(), 2.0, 1e-12);  // round the corner
}

TEST(SpeedProfile, TheTimedConflictCheckPassesTheScheduleTheRadialCheckBlocks) {
  const MovingObstacle m = crosser(3.0);
  const auto base = std::make_shared<EmptySpace>();
  const MotionConfig c = motion();
  const auto p = planSpeedProfile(kLine, {m}, 0.0, 1.5, kBodyR, c, limits());
  ASSERT_TRUE(p);
  const auto profile = std::make_shared<const SpeedProfile>(*p);
  const mavplan::RobotBody body = mavplan::RobotBody::sphere(kBodyR);
  // Arrival at distance / planning speed meets the mover at the crossing ...
  const auto radial = predictMovers(base, {m}, kLine[0], 0.0, c);
  EXPECT_FALSE(radial->isSegmentFree(kLine[0], kLine[1], body));
  // obstacleNear sees the predicted mover as isFree does (the empty map answers exactly).
  int near = 0;
  for (double f = 0.0; f <= 1.0; f += 0.01) {
    const Vec3 q = kLine[0] + f * (kLine[1] - kLine[0]);
    ASSERT_EQ(radial->obstacleNear(q, kBodyR, 0.3), !radial->isFree(q, body)) << f;
    near += !radial->isFree(q, body);
  }
  EXPECT_GT(near, 0);
  // ... the schedule gets there after it has passed.
  const auto timed = predictMovers(base, {m}, kLine[0], 0.0, c, 0.0, profile);
  EXPECT_TRUE(timed->isSegmentFree(kLine[0], kLine[1], body));
  // A schedule through the mover is caught: the free-flight one.
  const auto straight =
      std::make_shared<const SpeedProfile>(*planSpeedProfile(kLine, {}, 0.0, 1.5, kBodyR, c, limits()));
  const auto blind = predictMovers(base, {m}, kLine[0], 0.0, c, 0.0, straight);
  EXPECT_FALSE(blind->isSegmentFree(kLine[0], kLine[1], body));
}

namespace {
// Voxel centres 0.2 m apart: what a map built from scans answers.
class VoxelPoints final : public mavplan::ObstacleQuery {
 public:
  explicit VoxelPoints(std::vector<Vec3> centres) : centres_(std::move(centres)) {}
  bool isFree(const Vec3& p, const mavplan::RobotBody& body) const override {
    for (const Vec3& c : centres_)
      if ((c - p).norm() < body.boundingRadius() + kHalfDiagonal) return false;
    return true;
  }
  bool isSegmentFree(const Vec3& a, const Vec3& b, const mavplan::RobotBody& body) const override {
    for (double f = 0.0; f <= 1.0; f += 0.01)
      if (!isFree(a + f * (b - a), body)) return false;
    return true;
  }
  double clearance(const Vec3&, const mavplan::RobotBody&) const override { return 0.0; }
  std::optional<mavplan::NearestObstacle> nearestObstacle(const Vec3&) const override { return std::nullopt; }
  std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const override {
    std::vector<Vec3> out;
    for (const Vec3& c : centres_)
      if ((c - center).norm() <= radius_m) out.push_back(c);
    return out;
  }
  double resolution_m() const override { return 0.2; }

 private:
  static constexpr double kHalfDiagonal = 0.1732;
  std::vector<Vec3> centres_;
};
}  // namespace

TEST(MoverMask, TheMoversOwnPointsAreFreedAndEverythingElseStays) {
  // A mover's visible face at x = 5 (on the line) and a trunk at x = 8, both in the map.
  std::vector<Vec3> centres;
  for (double y = -0.4; y <= 0.41; y += 0.2) centres.push_back(Vec3(4.6, y, 2.0));
  centres.push_back(Vec3(8.0, 0.0, 2.0));
  const auto map = std::make_shared<VoxelPoints>(centres);
  MovingObstacle m = crosser(0.0, 1.0, 0.8);  // at (5, 0) now: measured 0.5 m + 0.3 m inflation
  const mavplan::RobotBody body = mavplan::RobotBody::sphere(kBodyR);
  const auto masked = maskMovers(map, {m}, 0.0);
  EXPECT_FALSE(map->isSegmentFree(Vec3(3, 0, 2), Vec3(6, 0, 2), body));
  EXPECT_TRUE(masked->isSegmentFree(Vec3(3, 0, 2), Vec3(6, 0, 2), body));
  EXPECT_TRUE(masked->isFree(Vec3(4.6, 0, 2), body));
  EXPECT_TRUE(map->obstacleNear(Vec3(4.6, 0, 2), kBodyR, 0.3));
  EXPECT_FALSE(masked->obstacleNear(Vec3(4.6, 0, 2), kBodyR, 0.3)) << "masked as isFree masks it";
  EXPECT_TRUE(masked->obstacleNear(Vec3(8, 0.2, 2), kBodyR, 0.3)) << "the trunk stays";
  for (const double bad : {std::nan(""), -1.0, std::numeric_limits<double>::infinity()}) {
    EXPECT_TRUE(masked->obstacleNear(Vec3(1, 5, 2), bad, 0.3)) << "no valid radius: " << bad;
    EXPECT_TRUE(map->obstacleNear(Vec3(1, 5, 2), bad, 0.3)) << "the default, no valid radius: " << bad;
  }
  EXPECT_TRUE(masked->obstacleNear(Vec3(std::nan(""), 5, 2), kBodyR, 0.3));
  EXPECT_FALSE(masked->isSegmentFree(Vec3(6, 0, 2), Vec3(9, 0, 2), body));  // the trunk stays
  EXPECT_FALSE(masked->isFree(Vec3(8, 0.2, 2), body));
  EXPECT_EQ(masked->obstaclesWithin(Vec3(6, 0, 2), 3.0).size(), 1u);
  // Above the mover's height: nothing is masked there.
  m.z_min = 3.0, m.z_max = 4.0;
  EXPECT_FALSE(maskMovers(map, {m}, 0.0)->isSegmentFree(Vec3(3, 0, 2), Vec3(6, 0, 2), body));
  // No movers: the map itself.
  EXPECT_EQ(maskMovers(map, {}, 0.0), map);
  // A coasted mover (unseen in the latest scan) left no points where it is predicted: whatever
  // is there, such as the trunk it merged with, stays.
  m.z_min = 0.0, m.z_max = 4.0;
  m.coasted = true;
  EXPECT_FALSE(maskMovers(map, {m}, 0.0)->isSegmentFree(Vec3(3, 0, 2), Vec3(6, 0, 2), body));
}

// T_online itself is taken for a timed plan only if the estimator's conflict check would pass it
// too: the margin on every stretch, the first one included unless the vehicle already sits in
// the margin (then the plain body there: its way out). A first stretch grazing a trunk within
// the margin was taken, the conflict check refused it at once, and the two answered each other
// for 260 s with the vehicle standing still (campaign group seed 8).
TEST(SpaceTime, TOnlineIsTakenOnlyWhereTheConflictCheckPassesIt) {
  const mavplan::RobotBody body = mavplan::RobotBody::sphere(kBodyR);
  const double margin = 0.3;  // 0.6 m with the body, plus the voxel's 0.17 m half diagonal
  ReplanRequest request;
  request.start = Vec3(0, 0, 2);
  request.target = {{0, 0, 2}, {5, 0, 2}, {10, 0, 2}};
  int planner_calls = 0;
  const Replanner planner = [&](const ReplanRequest&, const mavplan::ObstacleQueryPtr&) {
    ++planner_calls;
    return ReplanOutcome{};
  };
  auto input = [&](std::vector<Vec3> trunk) {
    return SpaceTimeInput{request, std::make_shared<VoxelPoints>(std::move(trunk)), {}, 0.0, 0.0, body,
                          margin};
  };
  // A trunk 0.75 m beside the first stretch, the vehicle 3 m from it: within the margin, not
  // within the body.
  const ReplanOutcome grazing =
      spaceTimeReplan(planner, input({Vec3(3, 0.75, 2)}), motion(), limits(), false);
  EXPECT_FALSE(grazing.solved);
  EXPECT_NE(grazing.message.find("blocked by the map"), std::string::npos) << grazing.message;
  // The vehicle inside the margin beside it: the first stretch is its way out.
  const ReplanOutcome way_out = spaceTimeReplan(planner, input({Vec3(0, 0.6, 2)}), motion(), limits(), false);
  EXPECT_TRUE(way_out.solved) << way_out.message;
  // Nothing near: taken.
  EXPECT_TRUE(spaceTimeReplan(planner, input({Vec3(3, 3, 2)}), motion(), limits(), false).solved);
  EXPECT_EQ(planner_calls, 0);
}
