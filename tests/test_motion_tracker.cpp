// Moving-obstacle clustering, tracking, prediction and evasion (pure logic, no threads).
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/safety.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <vector>

using namespace mavplan;
using namespace mavplan::executive;

namespace {

// A map with no obstacles, or with everything at y > wall_y occupied.
class HalfPlaneQuery final : public ObstacleQuery {
 public:
  explicit HalfPlaneQuery(double wall_y = 1e9) : wall_y_(wall_y) {}
  bool isFree(const Vec3& p, const RobotBody& body) const override { return p.y() + body.radius_m < wall_y_; }
  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const override {
    return isFree(a, body) && isFree(b, body);
  }
  double clearance(const Vec3& p, const RobotBody& body) const override {
    return wall_y_ - p.y() - body.radius_m;
  }
  std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const override {
    if (wall_y_ > 1e8) return std::nullopt;
    return NearestObstacle{Vec3(p.x(), wall_y_, p.z()), wall_y_ - p.y()};
  }
  std::vector<Vec3> obstaclesWithin(const Vec3&, double) const override { return {}; }
  double resolution_m() const override { return 0.1; }

 private:
  double wall_y_;
};

// The lidar-facing half of a vertical cylinder of radius r centred at c, from z0 to z1.
void addCylinder(std::vector<Eigen::Vector3f>& pts, const Vec3& c, double r, double z0, double z1) {
  for (double z = z0; z <= z1 + 1e-9; z += 0.1)
    for (int k = 0; k < 12; ++k) {
      const double a = M_PI / 2 + k * M_PI / 11.0;  // the face towards -x
      pts.emplace_back(static_cast<float>(c.x() + r * std::cos(a)),
                       static_cast<float>(c.y() + r * std::sin(a)), static_cast<float>(z));
    }
}

// Obstacle points in the plane z = 2 (rings around the origin): exact point-to-body tests.
class PlanePoints final : public ObstacleQuery {
 public:
  // Points every 0.02 m of arc on a circle of radius `r` round the origin, except within
  // `gap_deg` of the +x axis.
  void ring(double r, double gap_deg = 0.0) {
    const int n = static_cast<int>(2.0 * M_PI * r / 0.02);
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      if (std::abs(std::remainder(a, 2.0 * M_PI)) < gap_deg * M_PI / 180.0) continue;
      points_.emplace_back(r * std::cos(a), r * std::sin(a), 2.0);
    }
  }
  bool isFree(const Vec3& p, const RobotBody& body) const override { return isSegmentFree(p, p, body); }
  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const override {
    const Vec3 ab = b - a;
    for (const Vec3& q : points_) {
      const double f =
          ab.squaredNorm() > 0.0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      if ((q - (a + f * ab)).norm() <= body.boundingRadius()) return false;
    }
    return true;
  }
  double clearance(const Vec3&, const RobotBody&) const override { return 0.0; }
  std::optional<NearestObstacle> nearestObstacle(const Vec3&) const override { return std::nullopt; }
  std::vector<Vec3> obstaclesWithin(const Vec3&, double) const override { return {}; }
  double resolution_m() const override { return 0.02; }

 private:
  std::vector<Vec3> points_;
};

MotionConfig config() {
  MotionConfig c;
  c.enabled = true;
  return c;
}

MovingObstacle mover(const Vec3& c, const Vec3& v, double radius = 0.5) {
  MovingObstacle m;
  m.id = 7;
  m.center = c;
  m.velocity_mps = v;
  m.radius_m = radius;
  m.z_min = 0.0;
  m.z_max = 4.0;
  return m;
}

// Predictions at 1 m/s with a fixed +-0.5 s window, 6 s ahead: easy to reason about.
MotionConfig fixedWindow() {
  MotionConfig c = config();
  c.planning_speed_mps = 1.0;
  c.early_slack_s = 0.5;
  c.late_slack_s = 0.5;
  c.slack_growth = 0.0;
  c.prediction_horizon_s = 6.0;
  return c;
}

}  // namespace

TEST(MotionTracker, ClustersCompactObjectsAndDropsGroundAndWalls) {
  std::vector<Eigen::Vector3f> pts;
  addCylinder(pts, Vec3(5, 0, 0), 0.3, 1.0, 3.0);
  addCylinder(pts, Vec3(5, 3, 0), 0.2, 1.0, 3.0);
  for (double x = 0; x < 10; x += 0.1) pts.emplace_back(static_cast<float>(x), 0.0f, 0.05f);  // ground
  for (double y = -8; y < -2; y += 0.1)  // a wall, 6 m wide
    for (double z = 1; z < 3; z += 0.2) pts.emplace_back(8.0f, static_cast<float>(y), static_cast<float>(z));
  MotionConfig wide = config();  // the sensor sits on the ground here: a view wide enough for all
  wide.fov_up_deg = 60.0;
  wide.fov_down_deg = -60.0;
  const auto clusters = clusterPoints(pts, Vec3::Zero(), wide);
  ASSERT_EQ(clusters.size(), 2u);
  for (const Cluster& c : clusters) {
    EXPECT_NEAR(c.centroid.x(), 4.8, 0.15);
    EXPECT_TRUE(std::abs(c.centroid.y()) < 0.2 || std::abs(c.centroid.y() - 3.0) < 0.2);
    EXPECT_NEAR(c.z_min, 1.0, 1e-3);
    EXPECT_NEAR(c.z_max, 3.0, 1e-3);
    EXPECT_LT(c.radius_m, 0.35);
  }
}

TEST(MotionTracker, EstimatesTheVelocityOfAMovingClusterAndIgnoresStaticOnes) {
  MotionTracker tracker(config());
  const Vec3 v(1.0, -0.5, 0.0);
  for (int k = 0; k <= 8; ++k) {
    const double t = 0.1 * k;
    PointCloud scan;
    scan.stamp_s = t;
    addCylinder(scan.points, Vec3(6, 2, 0) + v * t, 0.3, 1.0, 3.0);  // the mover
    addCylinder(scan.points, Vec3(6, -3, 0), 0.25, 0.5, 4.0);        // a trunk
    tracker.update(scan, Vec3::Zero());
  }
  EXPECT_EQ(tracker.tracks(), 2u);
  const auto movers = tracker.movers();
  ASSERT_EQ(movers.size(), 1u);
  EXPECT_NEAR(movers[0].velocity_mps.x(), 1.0, 0.05);
  EXPECT_NEAR(movers[0].velocity_mps.y(), -0.5, 0.05);
  EXPECT_NEAR(movers[0].center.y(), 2.0 - 0.4, 0.15);
  EXPECT_GT(movers[0].radius_m, config().inflation_m);  // its own size plus the inflation
  EXPECT_NEAR(movers[0].centerAt(1.8).x(), movers[0].center.x() + 1.0, 0.1);
}

TEST(MotionTracker, NeedsAShortHistoryBeforeCallingATrackMoving) {
  MotionTracker tracker(config());
  for (int k = 0; k < 2; ++k) {  // two scans 0.1 s apart: too short a span to trust
    PointCloud scan;
    scan.stamp_s = 0.1 * k;
    addCylinder(scan.points, Vec3(6 + 0.2 * k, 0, 0), 0.3, 1.0, 3.0);
    tracker.update(scan, Vec3::Zero());
  }
  EXPECT_TRUE(tracker.movers().empty());
}

TEST(MotionTracker, AClusterReachingTheEdgeOfTheLidarsViewHasNoKnownTop) {
  const MotionConfig c = config();  // +-15 deg, edge 2.5 deg
  const Vec3 sensor(0, 0, 2);
  // A crate 0.8 m tall at sensor height, 4 m away: its top (+5.7 deg) is seen.
  std::vector<Eigen::Vector3f> crate;
  addCylinder(crate, Vec3(4, 0, 0), 0.3, 1.6, 2.4);
  auto clusters = clusterPoints(crate, sensor, c);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_NEAR(clusters[0].z_max, 2.4, 1e-3);
  EXPECT_NEAR(clusters[0].z_min, 1.6, 1e-3);
  // A pole whose face is 2.2 m away, seen up to the top ring's height there (+15 deg: 2.59 m):
  // it may go on above.
  std::vector<Eigen::Vector3f> pole;
  addCylinder(pole, Vec3(2.5, 0, 0), 0.3, 1.6, 2.6);
  clusters = clusterPoints(pole, sensor, c);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_TRUE(std::isinf(clusters[0].z_max) && clusters[0].z_max > 0);
  EXPECT_NEAR(clusters[0].z_min, 1.6, 1e-3);
  // A mover from it keeps the unbounded top: no height passes over it.
  MotionTracker tracker(c);
  for (int i = 0; i < 6; ++i) {
    PointCloud scan;
    scan.stamp_s = 0.1 * i;
    for (const auto& p : pole) scan.points.push_back(p + Eigen::Vector3f(0, 0.1f * i, 0));
    tracker.update(scan, sensor);
  }
  const auto movers = tracker.movers();
  ASSERT_EQ(movers.size(), 1u);
  EXPECT_TRUE(std::isinf(movers[0].z_max));
}

TEST(MotionTracker, SegmentDistances) {
  EXPECT_NEAR(distanceToSegment2d(Vec3(1, 1, 5), Vec3(0, 0, 0), Vec3(2, 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(distanceToSegment2d(Vec3(3, 0, 0), Vec3(0, 0, 0), Vec3(2, 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(segmentDistance2d(Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(1, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(segmentDistance2d(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(2, 2, 0)), 2.0, 1e-12);
}

TEST(MotionTracker, PredictionBlocksWhereTheMoverWillBeWhenTheVehicleArrives) {
  const MotionConfig c = fixedWindow();
  // A mover 4 m ahead, 2 m to the side, crossing the path at 1 m/s.
  const auto base = std::make_shared<HalfPlaneQuery>();
  const auto q = predictMovers(base, {mover(Vec3(4, -2, 2), Vec3(0, 1, 0))}, Vec3(0, 0, 2), 0.0, c);
  const RobotBody body = RobotBody::sphere(0.3);
  // (4, 2) is ~4.5 s away at 1 m/s; the mover is then at (4, 2.5) +- 0.5 m: blocked.
  EXPECT_FALSE(q->isFree(Vec3(4, 2, 2), body));
  EXPECT_TRUE(q->isFree(Vec3(4, -2, 2), body));  // where it is now, but gone when the vehicle arrives
  EXPECT_FALSE(q->isSegmentFree(Vec3(0, 0, 2), Vec3(4, 3, 2), body));
  EXPECT_TRUE(q->isFree(Vec3(4, 2, 6), body));  // above it
  EXPECT_TRUE(q->isFree(Vec3(9, 6, 2), body));  // ~10.8 s away: beyond the horizon
  EXPECT_LT(q->clearance(Vec3(4, 2, 2), body), 0.0);
  EXPECT_TRUE(q->nearestObstacle(Vec3(4, 3.5, 2)).has_value());
  // No movers: the snapshot itself.
  EXPECT_EQ(predictMovers(base, {}, Vec3::Zero(), 0.0, c), base);
}

// A map that counts the bodies it was asked to prepare and offers an occupancy grid.
class PreparedQuery final : public ObstacleQuery {
 public:
  bool isFree(const Vec3&, const RobotBody&) const override { return true; }
  bool isSegmentFree(const Vec3&, const Vec3&, const RobotBody&) const override { return true; }
  double clearance(const Vec3&, const RobotBody&) const override { return 1e9; }
  std::optional<NearestObstacle> nearestObstacle(const Vec3&) const override { return std::nullopt; }
  std::vector<Vec3> obstaclesWithin(const Vec3&, double) const override { return {}; }
  void prepare(const RobotBody& body) const override { prepared.push_back(body.boundingRadius()); }
  std::optional<BodyOccupancyGrid> occupancyGrid(const RobotBody&) const override {
    return BodyOccupancyGrid{};
  }
  double resolution_m() const override { return 0.1; }
  mutable std::vector<double> prepared;
};

TEST(MotionTracker, ThePredictionPreparesTheMapButKeepsItsGridToItself) {
  const auto base = std::make_shared<PreparedQuery>();
  const auto q =
      predictMovers(base, {mover(Vec3(4, -2, 2), Vec3(0, 1, 0))}, Vec3(0, 0, 2), 0.0, fixedWindow());
  ASSERT_NE(q, base);
  q->prepare(RobotBody::sphere(0.3));
  ASSERT_EQ(base->prepared.size(), 1u);
  EXPECT_DOUBLE_EQ(base->prepared[0], 0.3);
  // The map's grid has no movers in it: a planner reading it would fly through them.
  EXPECT_FALSE(q->occupancyGrid(RobotBody::sphere(0.3)).has_value());
}

TEST(MotionTracker, SegmentsAreTimedAlongTheirLength) {
  const MotionConfig c = fixedWindow();
  const auto base = std::make_shared<HalfPlaneQuery>();
  const RobotBody body = RobotBody::sphere(0.1);
  const Vec3 o(0, 0, 2), end(5, 0, 2);
  // Crossing the path at t = 2.5 s; the vehicle gets there at t = 4 s, when the mover is 1.5 m
  // past: free, although the segment and the mover's track over the segment's whole time span
  // cross.
  auto passed = mover(Vec3(4, -2.5, 2), Vec3(0, 1, 0));
  passed.radius_m = 0.2;
  EXPECT_TRUE(predictMovers(base, {passed}, o, 0.0, c)->isSegmentFree(o, end, body));
  // Crossing at t = 4 s, when the vehicle is there: blocked.
  auto meets = mover(Vec3(4, -4, 2), Vec3(0, 1, 0));
  meets.radius_m = 0.2;
  EXPECT_FALSE(predictMovers(base, {meets}, o, 0.0, c)->isSegmentFree(o, end, body));
  // A replan's wider margin: 0.5 m more blocks the pieces the mover passes ~0.56 m from, but
  // not the vehicle's own position beside a mover 0.15 m clear of the body.
  EXPECT_FALSE(predictMovers(base, {passed}, o, 0.0, c, 0.5)->isSegmentFree(o, end, body));
  auto beside = mover(Vec3(0, -0.45, 2), Vec3(1, 0, 0));
  beside.radius_m = 0.2;
  EXPECT_TRUE(predictMovers(base, {beside}, o, 0.0, c)->isFree(o, body));
  EXPECT_TRUE(predictMovers(base, {beside}, o, 0.0, c, 0.5)->isFree(o, body));
  EXPECT_FALSE(predictMovers(base, {beside}, o, 0.0, c, 0.5)->isFree(Vec3(1.5, 0, 2), body));
  // Crossing at t = 4.4 s: inside the slack, blocked too.
  auto late = mover(Vec3(4, -4.4, 2), Vec3(0, 1, 0));
  late.radius_m = 0.2;
  EXPECT_FALSE(predictMovers(base, {late}, o, 0.0, c)->isSegmentFree(o, end, body));
}

TEST(MotionTracker, EvadesAMoverClosingInOnAHoveringVehicle) {
  const MotionConfig c = config();
  const RobotBody body = RobotBody::sphere(0.3);
  const Vec3 p(0, 0, 2);
  // From behind along +x at 1.5 m/s: contact in about 1.5 s.
  const std::vector<MovingObstacle> threat{mover(Vec3(-3, 0, 2), Vec3(1.5, 0, 0))};
  const EvasionDecision d = chooseEvasion(p, Vec3::Zero(), threat, 0.0, body, nullptr, c);
  ASSERT_TRUE(d.evade);
  EXPECT_LT(d.predicted_gap_m, 0.0);
  EXPECT_NEAR(d.direction.norm(), 1.0, 1e-9);
  // Out of its line of motion, not ahead of it: mostly across (starting from a hover, a little
  // forward gains room while the vehicle accelerates).
  EXPECT_GT(std::abs(d.direction.y()), 0.9);
  // A wall at y > 0.5: the escape must not go there.
  const HalfPlaneQuery wall(0.5);
  const EvasionDecision w = chooseEvasion(p, Vec3::Zero(), threat, 0.0, body, &wall, c);
  ASSERT_TRUE(w.evade);
  EXPECT_LE(w.direction.y(), 1e-9);
  // Moving away, or passing wide: nothing to do.
  EXPECT_FALSE(
      chooseEvasion(p, Vec3::Zero(), {mover(Vec3(-3, 0, 2), Vec3(-1, 0, 0))}, 0.0, body, nullptr, c).evade);
  EXPECT_FALSE(
      chooseEvasion(p, Vec3::Zero(), {mover(Vec3(-3, 3, 2), Vec3(1.5, 0, 0))}, 0.0, body, nullptr, c).evade);
  // Within evade_distance_m but leaving: the gap only grows, nothing to do; touching: evade.
  EXPECT_FALSE(
      chooseEvasion(p, Vec3::Zero(), {mover(Vec3(-1.1, 0, 2), Vec3(-1, 0, 0))}, 0.0, body, nullptr, c).evade);
  EXPECT_TRUE(
      chooseEvasion(p, Vec3::Zero(), {mover(Vec3(-0.7, 0, 2), Vec3(-1, 0, 0))}, 0.0, body, nullptr, c).evade);
}

// When the safety margin blocks every way out, the plain body may escape (holding would leave
// the vehicle in the mover's way), but never in a direction worse than braking to a hover.
TEST(MotionTracker, EvadesWithThePlainBodyWhenTheMarginBlocksEveryWayButNeverTowardTheMover) {
  const MotionConfig c = config();
  const RobotBody body = RobotBody::sphere(0.3);
  const Vec3 p(0, 0, 2);
  const std::vector<MovingObstacle> behind{mover(Vec3(-3, 0, 2), Vec3(1.5, 0, 0))};
  const std::vector<MovingObstacle> ahead{mover(Vec3(3, 0, 2), Vec3(-1.5, 0, 0))};
  // A ring at 2 m: 1.5 m of escape reaches it with the 0.3 m margin (0.6 m), not without.
  PlanePoints ring;
  ring.ring(2.0);
  const EvasionDecision with = chooseEvasion(p, Vec3::Zero(), behind, 0.0, body, &ring, c, 0.0);
  ASSERT_TRUE(with.evade);
  EXPECT_FALSE(with.plain_body) << "no margin asked: the first pass finds it";
  const EvasionDecision d = chooseEvasion(p, Vec3::Zero(), behind, 0.0, body, &ring, c, 0.3);
  ASSERT_TRUE(d.evade);
  EXPECT_TRUE(d.plain_body);
  EXPECT_GT(std::abs(d.direction.y()), 0.9) << "out of the mover's line, as with the margin";
  // A second ring at 1.05 m, open only within 20 degrees of +x: the plain body's one way out
  // runs along +x. Ahead of a mover from behind it gains room over hovering; into a mover
  // coming head-on it loses room: hold.
  PlanePoints narrow = ring;
  narrow.ring(1.05, 20.0);
  const EvasionDecision flee = chooseEvasion(p, Vec3::Zero(), behind, 0.0, body, &narrow, c, 0.3);
  ASSERT_TRUE(flee.evade);
  EXPECT_TRUE(flee.plain_body);
  EXPECT_NEAR(flee.direction.x(), 1.0, 1e-9);
  const EvasionDecision into = chooseEvasion(p, Vec3::Zero(), ahead, 0.0, body, &narrow, c, 0.3);
  ASSERT_TRUE(into.evade);
  EXPECT_FALSE(into.plain_body);
  EXPECT_EQ(into.direction, Vec3::Zero()) << "every way out is blocked or worse than a hover";
  // Closed all round for the plain body too: hold, as before.
  PlanePoints closed = ring;
  closed.ring(1.05);
  const EvasionDecision none = chooseEvasion(p, Vec3::Zero(), behind, 0.0, body, &closed, c, 0.3);
  ASSERT_TRUE(none.evade);
  EXPECT_EQ(none.direction, Vec3::Zero());
}

TEST(MotionTracker, RejectsBadConfig) {
  MotionConfig c = config();
  c.voxel_m = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = config();
  c.min_speed_mps = 10.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = config();
  c.early_slack_s = std::nan("");
  EXPECT_THROW(MotionTracker{c}, std::invalid_argument);
  c = config();
  c.slack_growth = 1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = config();
  c.fov_down_deg = 20.0;  // above fov_up_deg
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = config();
  c.plan_margin_m = -0.1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

namespace {
// A mover's visible face (addCylinder) scanned at 10 Hz for 3 s along `truth`, then predicted
// 1, 2 and 3 s past the last scan: the distance from the true centroid at each horizon.
std::array<double, 3> predictionErrors(const std::function<Vec3(double)>& truth, bool turn_model) {
  MotionConfig c = config();
  c.turn_model = turn_model;
  MotionTracker tracker(c);
  std::vector<Eigen::Vector3f> face;
  addCylinder(face, Vec3::Zero(), 0.3, 1.0, 3.0);
  Vec3 offset = Vec3::Zero();  // the face's centroid from the axis
  for (const auto& p : face) offset += p.cast<double>() / static_cast<double>(face.size());
  const double t_last = 3.0;
  for (int k = 0; k <= 30; ++k) {
    PointCloud scan;
    scan.stamp_s = 0.1 * k;
    addCylinder(scan.points, truth(scan.stamp_s), 0.3, 1.0, 3.0);
    tracker.update(scan, Vec3(-8, 0, 2));
  }
  const auto movers = tracker.movers();
  std::array<double, 3> errors{};
  if (movers.size() != 1) {
    ADD_FAILURE() << movers.size() << " movers";
    return errors;
  }
  for (int h = 1; h <= 3; ++h)
    errors[h - 1] = horizontalNorm(movers[0].centerAt(t_last + h) - (truth(t_last + h) + offset));
  return errors;
}

// A pole circling at 1.5 m/s on a 3 m radius (0.5 rad/s), as the simulator's circling movers do.
Vec3 circling(double t) { return Vec3(3.0 * std::sin(0.5 * t), 3.0 - 3.0 * std::cos(0.5 * t), 0.0); }
Vec3 straight(double t) { return Vec3(1.5 * t, 0.3 * t, 0.0); }

TEST(MotionPrediction, ACirclingMoverIsPredictedAlongItsArc) {
  const auto turning = predictionErrors(circling, true);
  const auto line = predictionErrors(circling, false);
  std::cout << "circling mover, prediction error at 1/2/3 s: turn model " << turning[0] << " / " << turning[1]
            << " / " << turning[2] << " m, constant velocity " << line[0] << " / " << line[1] << " / "
            << line[2] << " m\n";
  EXPECT_LT(turning[0], 0.15);
  EXPECT_LT(turning[1], 0.3);
  EXPECT_LT(turning[2], 0.6);
  EXPECT_GT(line[1], 1.0);  // a straight line leaves the arc: what the turn model is for
}

TEST(MotionPrediction, AStraightMoverStaysOnItsLine) {
  const auto turning = predictionErrors(straight, true);
  std::cout << "straight mover, prediction error at 1/2/3 s: " << turning[0] << " / " << turning[1] << " / "
            << turning[2] << " m\n";
  for (double e : turning) EXPECT_LT(e, 0.1);
}

TEST(MotionPrediction, ATurningMoverBlocksItsArcNotItsTangent) {
  MotionConfig c = fixedWindow();
  c.early_slack_s = c.late_slack_s = 0.2;
  const auto base = std::make_shared<HalfPlaneQuery>();
  const RobotBody body = RobotBody::sphere(0.3);
  MovingObstacle m = mover(Vec3(0, 0, 2), Vec3(1.5, 0, 0), 0.4);
  m.yaw_rate_rps = 0.5;
  // The vehicle 4 m from both points (arrival at 4 s, 1 m/s): the mover is then on its arc at
  // 3 (sin 2, 1 - cos 2), not on its tangent at (6, 0).
  const Vec3 arc(3 * std::sin(2.0), 3 - 3 * std::cos(2.0), 2), tangent(6, 0, 2);
  const Vec3 vehicle_for_arc = arc + Vec3(0, 4, 0), vehicle_for_tangent = tangent + Vec3(0, -4, 0);
  EXPECT_FALSE(predictMovers(base, {m}, vehicle_for_arc, 0.0, c)->isFree(arc, body));
  EXPECT_TRUE(predictMovers(base, {m}, vehicle_for_tangent, 0.0, c)->isFree(tangent, body));
  EXPECT_FALSE(predictMovers(base, {m}, vehicle_for_arc, 0.0, c)
                   ->isSegmentFree(arc - Vec3(1, 0, 0), arc + Vec3(1, 0, 0), body));
  m.yaw_rate_rps = 0.0;  // the same mover on a straight line: the other way round
  EXPECT_TRUE(predictMovers(base, {m}, vehicle_for_arc, 0.0, c)->isFree(arc, body));
  EXPECT_FALSE(predictMovers(base, {m}, vehicle_for_tangent, 0.0, c)->isFree(tangent, body));
  EXPECT_NEAR((m.centerAt(2.0) - Vec3(3, 0, 2)).norm(), 0.0, 1e-12);
}
}  // namespace
