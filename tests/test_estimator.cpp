// The trajectory estimator as pure logic: Eq. 1 split, the T_target spline, the sliding window,
// pops at delta, one replan request per conflict, replacement by T_projected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mavplan/errors.hpp>
#include <mavplan/executive/trajectory_estimator.hpp>
#include <mavplan/path_metrics.hpp>
#include <mavplan/world.hpp>

namespace {

using mavplan::FclWorld;
using mavplan::Path3;
using mavplan::Vec3;
using namespace mavplan::executive;

EstimatorConfig config() {
  EstimatorConfig c;
  c.split_distance_m = 1.0;
  c.replanning_distance_m = 6.0;
  c.obs_avoid_distance_m = 4.0;
  c.delta_m = 0.6;
  c.spline_step_m = 0.5;
  return c;
}

TEST(SplitWaypoints, NoSegmentLongerThanTheSplitDistanceAndEvenStepsFromP1) {
  const Path3 in{{0, 0, 2}, {10, 0, 2}, {10, 3.5, 5}};
  const Path3 out = splitWaypoints(in, 1.0);
  ASSERT_GE(out.size(), 15u);
  for (std::size_t i = 1; i < out.size(); ++i) EXPECT_LE((out[i] - out[i - 1]).norm(), 1.0 + 1e-9);
  // Eq. 1 steps exactly split_distance from p1 along p2 - p1: 1 m steps, then the remainder.
  EXPECT_NEAR((out[1] - out[0]).norm(), 1.0, 1e-9);
  EXPECT_NEAR(out[3].x(), 3.0, 1e-9);
  EXPECT_NEAR(out[3].y(), 0.0, 1e-9);
  // The original waypoints are all kept.
  for (const Vec3& w : in) {
    bool found = false;
    for (const Vec3& p : out) found = found || (p - w).norm() < 1e-9;
    EXPECT_TRUE(found) << w.transpose();
  }
  // The diagonal segment: points on the line from (10,0,2) to (10,3.5,5).
  const Vec3 dir = (in[2] - in[1]).normalized();
  const Vec3 p = out[11];
  EXPECT_NEAR(((p - in[1]).cross(dir)).norm(), 0.0, 1e-9);
  EXPECT_THROW(splitWaypoints(in, 0.0), std::invalid_argument);
}

TEST(TrajectoryEstimatorTarget, SplinePassesNearTheWaypointsAndIsSmooth) {
  const Path3 square{{0, 0, 3}, {20, 0, 3}, {20, 20, 3}, {0, 20, 3}, {0, 0, 3}};
  TrajectoryEstimator est(square, config());
  const Path3& t = est.target();
  ASSERT_GT(t.size(), 100u);
  EXPECT_NEAR((t.front() - square.front()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((t.back() - square.back()).norm(), 0.0, 1e-9);
  // Every waypoint within the corner-cutting tolerance of the quadratic spline on 1 m splits.
  for (const Vec3& w : square)
    EXPECT_LT((mavplan::closestPointOnPath(t, w) - w).norm(), 0.4) << w.transpose();
  // Smooth: even spacing, and the heading changes by small steps even at the 90 degree corners.
  double max_turn = 0.0;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    const Vec3 a = (t[i] - t[i - 1]).normalized(), b = (t[i + 1] - t[i]).normalized();
    max_turn = std::max(max_turn, std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
    EXPECT_LT((t[i] - t[i - 1]).norm(), 0.8);
  }
  EXPECT_LT(max_turn, 1.0);  // rad per 0.5 m step: the turn is spread out; the polyline turns 1.57 at once
  for (const Vec3& p : t) EXPECT_NEAR(p.z(), 3.0, 1e-9);
}

TEST(TrajectoryEstimatorWindow, WindowIsBoundedAndSlidesAndPopsAtDelta) {
  TrajectoryEstimator est({{0, 0, 2}, {30, 0, 2}}, config());
  EXPECT_FALSE(est.next());
  Vec3 p(0, 0, 2);
  est.update(p, nullptr);
  ASSERT_TRUE(est.next());
  // The window holds the points within replanning_distance_m along the path, no more.
  auto windowLength = [&](const Vec3& from) {
    double d = 0.0;
    Vec3 prev = from;
    for (const Vec3& q : est.online()) d += (q - prev).norm(), prev = q;
    return d;
  };
  EXPECT_GE(windowLength(p), 6.0 - 0.5);
  EXPECT_LT(windowLength(p), 6.0 + 0.5 + 1e-9);
  EXPECT_FALSE(est.rest().empty());
  // P_next is never within delta of P_current after an update (it was popped).
  EXPECT_GE((*est.next() - p).norm(), 0.6);
  // Moving to just outside delta of P_next pops nothing; inside pops it.
  const Vec3 next = *est.next();
  const std::size_t before = est.online().size() + est.rest().size();
  EXPECT_EQ(est.update(next + Vec3(-0.7, 0, 0), nullptr).popped, 0u);
  const auto u = est.update(next + Vec3(-0.5, 0, 0), nullptr);
  EXPECT_GE(u.popped, 1u);
  EXPECT_EQ(est.online().size() + est.rest().size(), before - u.popped);
  // Flying along the line to the end finishes the trajectory.
  bool done = false;
  for (double x = 0; x <= 30.0 && !done; x += 0.2) done = est.update(Vec3(x, 0, 2), nullptr).done;
  EXPECT_TRUE(done);
  EXPECT_TRUE(est.finished());
}

TEST(TrajectoryEstimatorConflict, ConflictTriggersExactlyOneRequestUntilAnswered) {
  FclWorld world;
  world.addBox(Vec3(3, 0, 2), Vec3(0.4, 0.4, 4));  // on the path, 3 m ahead
  auto snapshot = std::make_shared<FclWorld>();    // free world for later
  TrajectoryEstimator est({{0, 0, 2}, {30, 0, 2}}, config());
  const Vec3 p(0, 0, 2);
  const auto first = est.update(p, &world);
  ASSERT_TRUE(first.conflict);
  ASSERT_TRUE(first.request);
  EXPECT_TRUE(est.replanPending());
  EXPECT_NEAR((first.request->start - p).norm(), 0.0, 1e-12);
  EXPECT_NEAR((first.request->goal - est.online().back()).norm(), 0.0, 1e-12);
  EXPECT_GT(first.request->goal.x(), 5.0);
  EXPECT_NEAR(first.conflict_distance_m, 2.5, 0.6);
  // Further cycles see the conflict but ask no more.
  int requests = 1;
  for (int i = 0; i < 20; ++i) {
    const auto u = est.update(p, &world);
    EXPECT_TRUE(u.conflict);
    requests += u.request ? 1 : 0;
  }
  EXPECT_EQ(requests, 1);
  // A stale id is ignored; the right one replaces T_online with T_projected.
  EXPECT_FALSE(est.applyReplan(first.request->id + 1, {p, first.request->goal}, p));
  const Path3 projected{p, Vec3(1, 1.5, 2), Vec3(5, 1.5, 2), first.request->goal};
  ASSERT_TRUE(est.applyReplan(first.request->id, projected, p));
  EXPECT_FALSE(est.replanPending());
  for (const Vec3& q : est.online()) EXPECT_LT(mavplan::closestPointOnPath(projected, q).y() - q.y(), 1e-9);
  EXPECT_NEAR(est.online().front().y(), 1.0, 0.6);  // the detour, not the old straight line
  const auto after = est.update(p, &world);
  EXPECT_FALSE(after.conflict);
  EXPECT_FALSE(after.request);
}

TEST(TrajectoryEstimatorConflict, FailureAllowsANewRequestAndObstaclesOutsideTheZoneAreIgnored) {
  FclWorld far;
  far.addBox(Vec3(5.5, 0, 2), Vec3(0.4, 0.4, 4));  // in T_online but beyond the 4 m avoid zone
  TrajectoryEstimator est({{0, 0, 2}, {30, 0, 2}}, config());
  EXPECT_FALSE(est.update(Vec3(0, 0, 2), &far).conflict);
  FclWorld near;
  near.addBox(Vec3(2, 0, 2), Vec3(0.4, 0.4, 4));
  const auto u = est.update(Vec3(0, 0, 2), &near);
  ASSERT_TRUE(u.request);
  EXPECT_TRUE(est.replanFailed(u.request->id));
  EXPECT_FALSE(est.replanPending());
  const auto again = est.update(Vec3(0, 0, 2), &near);
  ASSERT_TRUE(again.request);
  EXPECT_NE(again.request->id, u.request->id);
}

TEST(TrajectoryEstimatorConflict, OccupiedWindowEndMovesTheGoalAlongThePath) {
  TrajectoryEstimator probe({{0, 0, 2}, {30, 0, 2}}, config());
  probe.update(Vec3(0, 0, 2), nullptr);
  const Vec3 end = probe.online().back();
  FclWorld world;
  world.addBox(Vec3(2, 0, 2), Vec3(0.4, 0.4, 4));
  world.addBox(end, Vec3(1.0, 1.0, 4));
  TrajectoryEstimator est({{0, 0, 2}, {30, 0, 2}}, config());
  const auto u = est.update(Vec3(0, 0, 2), &world);
  ASSERT_TRUE(u.request);
  EXPECT_GT(u.request->goal.x(), end.x() + 0.5);
  EXPECT_TRUE(world.isFree(u.request->goal, mavplan::RobotBody::sphere(0.6)));
}

// The goal itself occupied: a failure, unless the map without the movers says it is only a
// mover standing there, which a timed plan can wait out.
TEST(TrajectoryEstimatorConflict, AGoalOccupiedOnlyByAMoverStillGetsARequest) {
  const Path3 route{{0, 0, 2}, {5, 0, 2}};
  TrajectoryEstimator probe(route, config());
  probe.update(Vec3(0, 0, 2), nullptr);
  const Vec3 goal = probe.online().back();
  ASSERT_NEAR(goal.x(), 5.0, 1e-6);  // the whole route is in the window: no rest to move it along
  FclWorld static_map, with_mover;
  for (FclWorld* w : {&static_map, &with_mover}) w->addBox(Vec3(2, 0, 2), Vec3(0.4, 0.4, 4));
  with_mover.addBox(goal, Vec3(1.0, 1.0, 4));  // the mover on the goal
  {
    TrajectoryEstimator est(route, config());
    const auto u = est.update(Vec3(0, 0, 2), &with_mover);
    EXPECT_FALSE(u.request);
    EXPECT_EQ(u.error, "the end of the trajectory is inside an obstacle");
  }
  {
    TrajectoryEstimator est(route, config());
    const auto u = est.update(Vec3(0, 0, 2), &with_mover, &static_map);
    ASSERT_TRUE(u.request) << u.error;
    EXPECT_TRUE(u.error.empty());
    EXPECT_NEAR((u.request->goal - goal).norm(), 0.0, 1e-9);
  }
  {  // a static obstacle on the goal: no map can wait that out
    TrajectoryEstimator est(route, config());
    const auto u = est.update(Vec3(0, 0, 2), &with_mover, &with_mover);
    EXPECT_FALSE(u.request);
  }
}

// A vehicle inside the safety margin (not touching) whose T_online leads out of the margin is
// not in conflict: the path out must cross the margin. Staying inside it beyond margin_exit_m,
// or touching with the plain body, still is.
TEST(TrajectoryEstimatorConflict, LeavingTheMarginIsNotAConflictStayingInItIs) {
  const Vec3 p(0, 0, 2);  // body 0.3 m, inflated 0.6 m
  FclWorld beside;
  beside.addBox(Vec3(0, -0.7, 2), Vec3(0.4, 0.4, 4));  // face 0.5 m away: inside the margin only
  TrajectoryEstimator leaves({{0, 0, 2}, {30, 0, 2}}, config());
  EXPECT_FALSE(leaves.update(p, &beside).conflict);
  EstimatorConfig strict = config();
  strict.margin_exit_m = 0.0;
  TrajectoryEstimator old_rule({{0, 0, 2}, {30, 0, 2}}, strict);
  const auto u = old_rule.update(p, &beside);
  ASSERT_TRUE(u.conflict);
  EXPECT_LT(u.conflict_distance_m, 1.0);

  FclWorld wall;  // the same 0.5 m gap, along the whole path
  wall.addBox(Vec3(5, -0.7, 2), Vec3(12, 0.4, 4));
  TrajectoryEstimator along_wall({{0, 0, 2}, {30, 0, 2}}, config());
  const auto w = along_wall.update(p, &wall);
  ASSERT_TRUE(w.conflict);
  EXPECT_GE(w.conflict_distance_m, 1.0);
  EXPECT_LE(w.conflict_distance_m, config().margin_exit_m + 1.0);

  FclWorld touching;  // face 0.2 m away: the plain body touches it
  touching.addBox(Vec3(0, -0.4, 2), Vec3(0.4, 0.4, 4));
  TrajectoryEstimator touches({{0, 0, 2}, {30, 0, 2}}, config());
  EXPECT_TRUE(touches.update(p, &touching).conflict);
}

TEST(TrajectoryEstimatorInput, BadInputIsRefusedClearly) {
  EstimatorConfig bad = config();
  bad.delta_m = -1;
  EXPECT_THROW(TrajectoryEstimator({{0, 0, 1}, {1, 0, 1}}, bad), std::invalid_argument);
  EXPECT_THROW(TrajectoryEstimator({}, config()), std::invalid_argument);
  EXPECT_THROW(TrajectoryEstimator({{0, 0, 1}, {std::nan(""), 0, 1}}, config()), std::invalid_argument);
  const std::string path = std::string(MAVPLAN_TEST_DATA_DIR) + "/waypoints_test.csv";
  {
    std::ofstream f(path);
    f << "x,y,z\n0,0,2\n# comment\n5, 0, 2\n";
  }
  const Path3 w = readWaypointsCsv(path);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_DOUBLE_EQ(w[1].x(), 5.0);
  {
    std::ofstream f(path);
    f << "0,0,2\n1,oops,2\n";
  }
  try {
    readWaypointsCsv(path);
    FAIL();
  } catch (const mavplan::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace

namespace {
using mavplan::Path3;
using mavplan::Vec3;
using namespace mavplan::executive;

TEST(TrajectoryEstimatorSpeed, SlowsForCornersAndTheEnd) {
  EstimatorConfig c;
  c.replanning_distance_m = 8.0;
  c.obs_avoid_distance_m = 4.0;
  TrajectoryEstimator straight({{0, 0, 2}, {40, 0, 2}}, c);
  straight.update(Vec3(0, 0, 2), nullptr);
  EXPECT_NEAR(straight.speedLimit(Vec3(0, 0, 2), {2.0, 1.0, 1.0, 0.0}), 2.0, 1e-9);
  // Near the end: v^2 = 2 a d.
  for (double x = 0; x < 39; x += 0.25) straight.update(Vec3(x, 0, 2), nullptr);
  EXPECT_LT(straight.speedLimit(Vec3(39, 0, 2), {2.0, 1.0, 1.0, 0.0}), std::sqrt(2.0 * 1.0 * 1.0) + 1e-6);
  // A right-angle corner 1 m ahead limits the speed; 10 m ahead it does not.
  TrajectoryEstimator corner({{0, 0, 2}, {10, 0, 2}, {10, 10, 2}}, c);
  corner.update(Vec3(0, 0, 2), nullptr);
  EXPECT_NEAR(corner.speedLimit(Vec3(0, 0, 2), {2.0, 1.0, 1.0, 0.0}), 2.0, 1e-9);
  for (double x = 0; x <= 9.0; x += 0.25) corner.update(Vec3(x, 0, 2), nullptr);
  EXPECT_LT(corner.speedLimit(Vec3(9.0, 0, 2), {2.0, 1.0, 1.0, 0.0}), 1.8);
}
}  // namespace

namespace {
using mavplan::Path3;
using mavplan::Vec3;
using namespace mavplan::executive;

// An 8 m window with a 4 m avoid zone: the speed and tracking tests' estimator.
EstimatorConfig speedConfig() {
  EstimatorConfig c;
  c.replanning_distance_m = 8.0;
  c.obs_avoid_distance_m = 4.0;
  return c;
}

// A quarter circle of radius `r` at z = 2 from (0, 0) to (r, r), after a straight run in.
Path3 arcWaypoints(double r) {
  Path3 w{{-10, 0, 2}};
  for (int i = 0; i <= 90; i += 3) {
    const double a = i * M_PI / 180.0;
    w.emplace_back(r * std::sin(a), r - r * std::cos(a), 2);
  }
  return w;
}

TEST(TrajectoryEstimatorSpeed, TheTurnCapIsSqrtOfLateralAccelTimesRadiusWhateverThePointSpacing) {
  const double r = 3.0, a_lat = 1.0;
  for (double step : {0.05, 0.5}) {  // T_target's spacing
    EstimatorConfig c = speedConfig();
    c.spline_step_m = step;
    c.split_distance_m = 0.5;
    TrajectoryEstimator est(arcWaypoints(r), c);
    const Vec3 p(r * std::sin(0.3), r - r * std::cos(0.3), 2);  // on the arc
    for (double x = -10; x < 0; x += 0.25) est.update(Vec3(x, 0, 2), nullptr);
    est.update(p, nullptr);
    const Vec3 tangent(std::cos(0.3), std::sin(0.3), 0);  // flying along the arc
    const double limit = est.speedLimit(p, {10.0, 2.0, a_lat, 0.0}, tangent);
    EXPECT_NEAR(limit, std::sqrt(a_lat * r), 0.1 * std::sqrt(a_lat * r)) << "spacing " << step;
  }
}

TEST(TrajectoryEstimatorSpeed, TheTurnFromTheDirectionOfTravelOntoThePathSlowsIt) {
  const EstimatorConfig c = speedConfig();
  TrajectoryEstimator est({{0, 0, 2}, {20, 0, 2}}, c);
  est.update(Vec3(0, 0, 2), nullptr);
  const TrajectoryEstimator::SpeedLimits limits{2.0, 2.0, 1.0, 0.5};
  EXPECT_NEAR(est.speedLimit(Vec3(0, 0, 2), limits, Vec3(1.5, 0, 0)), 2.0, 1e-9);  // along the path
  // Flying across it (a new T_online at right angles): a 90° turn within the chord.
  EXPECT_LT(est.speedLimit(Vec3(0, 0, 2), limits, Vec3(0, 1.5, 0)), 1.0);
  EXPECT_NEAR(est.speedLimit(Vec3(0, 0, 2), limits, Vec3(0, 0.05, 0)), 2.0, 1e-9);  // hovering: no heading
}

TEST(TrajectoryEstimatorSpeed, TheTurnLeadStartsTheBrakingEarlier) {
  const EstimatorConfig c = speedConfig();
  TrajectoryEstimator corner({{0, 0, 2}, {10, 0, 2}, {10, 10, 2}}, c);
  for (double x = 0; x <= 7.0; x += 0.25) corner.update(Vec3(x, 0, 2), nullptr);
  const double no_lead = corner.speedLimit(Vec3(7.0, 0, 2), {3.0, 2.0, 1.0, 0.0});
  const double lead = corner.speedLimit(Vec3(7.0, 0, 2), {3.0, 2.0, 1.0, 0.5});
  EXPECT_LT(lead, no_lead - 0.2);
  EXPECT_GT(lead, 0.0);
}

TEST(TrajectoryEstimatorTracking, CrossTrackIsTheDistanceFromThePathBeingFollowed) {
  const EstimatorConfig c = speedConfig();
  TrajectoryEstimator est({{0, 0, 2}, {20, 0, 2}}, c);
  EXPECT_TRUE(std::isnan(est.crossTrackError(Vec3(0, 0, 2), 2.0)));  // no window yet
  for (double x = 0; x <= 5.0; x += 0.25) est.update(Vec3(x, 0, 2), nullptr);
  // Points are popped delta_m before the vehicle reaches them: on the line it is 0 anyway.
  EXPECT_NEAR(est.crossTrackError(Vec3(5.0, 0, 2), 2.0), 0.0, 1e-9);
  EXPECT_NEAR(est.crossTrackError(Vec3(5.0, 0.3, 2), 2.0), 0.3, 1e-9);
  EXPECT_NEAR(est.crossTrackError(Vec3(5.0, 0, 2.4), 2.0), 0.4, 1e-9);
}
}  // namespace
