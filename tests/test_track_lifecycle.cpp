// How tracks are born, kept and dropped: one cluster per trunk across the lidar's ring gaps,
// and a mover the lidar cannot see is coasted.
#include <mavplan/executive/motion_tracker.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace mavplan;
using namespace mavplan::executive;

namespace {

MotionConfig config() {
  MotionConfig c;
  c.enabled = true;
  return c;
}

// The face of a vertical cylinder towards -x, as a 16-ring lidar sees it from afar: rings
// `gap_m` apart from z0 to z1.
void addRings(std::vector<Eigen::Vector3f>& pts, const Vec3& c, double r, double z0, double z1,
              double gap_m) {
  for (double z = z0; z <= z1 + 1e-9; z += gap_m)
    for (int k = 0; k < 12; ++k) {
      const double a = M_PI / 2 + k * M_PI / 11.0;
      pts.emplace_back(static_cast<float>(c.x() + r * std::cos(a)),
                       static_cast<float>(c.y() + r * std::sin(a)), static_cast<float>(z));
    }
}

PointCloud scanAt(double t) {
  PointCloud scan;
  scan.stamp_s = t;
  return scan;
}

}  // namespace

TEST(TrackLifecycle, ATrunksRingsSeparatedByGapsAreOneCluster) {
  std::vector<Eigen::Vector3f> pts;
  addRings(pts, Vec3(10, 0, 0), 0.3, 0.8, 3.6, 0.7);  // 0.7 m between rings: more than two voxels
  const Vec3 sensor(0, 0, 2);
  EXPECT_EQ(clusterPoints(pts, sensor, config()).size(), 1u);
  MotionConfig plain = config();
  plain.vertical_link_m = plain.voxel_m;  // 26-connectivity alone: a band per ring
  EXPECT_EQ(clusterPoints(pts, sensor, plain).size(), 5u);
  // Rings further apart than the link are not one object.
  std::vector<Eigen::Vector3f> apart;
  addRings(apart, Vec3(10, 0, 0), 0.3, 0.8, 2.8, 2.0);
  EXPECT_EQ(clusterPoints(apart, sensor, config()).size(), 2u);
}

namespace {
// A mover crossing at 1 m/s along +y, 5 m ahead of the sensor, seen for 1 s; then scans go on
// without it (and with whatever `others` adds) until `until_s`. Returns when it was last
// published as a mover, and whether it was coasted then.
struct LastSeen {
  double t_s = -1.0;
  bool coasted = false;
  double radius_m = 0.0;
};
LastSeen lastPublished(const Vec3& sensor, double until_s,
                       const std::function<void(std::vector<Eigen::Vector3f>&, double)>& others,
                       const MotionConfig& c = config()) {
  MotionTracker tracker(c);
  LastSeen seen;
  for (int k = 0; k <= static_cast<int>(std::lround(until_s * 10)); ++k) {
    const double t = 0.1 * k;
    PointCloud scan = scanAt(t);
    if (t <= 1.0 + 1e-9) addRings(scan.points, Vec3(5, -1 + t, 0), 0.4, 1.6, 2.4, 0.2);
    others(scan.points, t);
    tracker.update(scan, sensor);
    for (const MovingObstacle& m : tracker.movers())
      if (horizontalNorm(m.velocity_mps - Vec3(0, 1, 0)) < 0.3) seen = {t, m.coasted, m.radius_m};
  }
  return seen;
}
}  // namespace

TEST(TrackLifecycle, AMoverThatVanishesInPlainViewIsDroppedAtTheTimeout) {
  const LastSeen seen = lastPublished(Vec3(0, 0, 2), 3.0, [](auto&, double) {});
  const double timeout = config().track_timeout_s;
  EXPECT_NEAR(seen.t_s, 1.0 + timeout, 0.11);
}

TEST(TrackLifecycle, AMoverBehindATrunkIsCoastedWithAGrowingRadius) {
  // A wide trunk at (3, 1.5) between the sensor and where the mover goes from t = 1 s on.
  const LastSeen seen = lastPublished(Vec3(0, 0, 2), 4.0, [](std::vector<Eigen::Vector3f>& pts, double) {
    addRings(pts, Vec3(3, 1.2, 0), 0.6, 0.6, 4.0, 0.2);
  });
  const double coast = config().coast_s;
  EXPECT_NEAR(seen.t_s, 1.0 + coast, 0.11);
  EXPECT_TRUE(seen.coasted);
  EXPECT_GT(seen.radius_m, 0.4 + config().inflation_m + 0.5 * coast * config().coast_spread_mps);
}

TEST(TrackLifecycle, AMoverBelowTheLidarsViewIsCoasted) {
  // The sensor 4 m above the mover's top, 5 m away: below a +-15 deg view once it is unseen.
  const LastSeen below = lastPublished(Vec3(0, 0, 6.5), 3.0, [](auto&, double) {});
  EXPECT_NEAR(below.t_s, 1.0 + config().coast_s, 0.11);
  // coast_s 0: dropped at the timeout like any other.
  MotionConfig c = config();
  c.coast_s = 0.0;
  const LastSeen dropped = lastPublished(
      Vec3(0, 0, 6.5), 3.0, [](auto&, double) {}, c);
  EXPECT_NEAR(dropped.t_s, 1.0 + c.track_timeout_s, 0.11);
}

// A mover passing just in front of a thick trunk: for about a second their points form one
// cluster, whose centroid sits on the trunk, beyond the mover (overtaking seed 42 in the
// campaign). The mover must stay a mover all along, with the same id, and keep a velocity the
// moment it shows again (a track reborn without one was no mover for three scans, and the
// evasion called it passed).
TEST(TrackLifecycle, AMoverPassingInFrontOfATrunkKeepsItsTrackAndItsVelocity) {
  const MotionConfig c = config();
  const Vec3 sensor(0, 0, 2);
  const Vec3 v(0.0, 1.5, 0.0);
  MotionTracker tracker(c);
  int id = 0, merged_scans = 0;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.1 * k;
    const Vec3 centre = Vec3(3.3, -3.0, 0.0) + v * t;
    PointCloud scan;
    scan.stamp_s = t;
    addRings(scan.points, centre, 0.3, 1.0, 3.0, 0.1);            // the mover
    addRings(scan.points, Vec3(4.0, 0, 0), 0.45, 0.5, 6.0, 0.1);  // the trunk
    tracker.update(scan, sensor);
    if (clusterPoints(scan.points, sensor, c).size() == 1) ++merged_scans;
    if (t < 0.55) continue;  // the velocity needs a short history first
    // One mover all along: the trunk's track, which takes the merged cluster, keeps its own
    // history, and does not follow the merged centroid (that made it a phantom mover).
    const auto movers = tracker.movers();
    ASSERT_EQ(movers.size(), 1u) << "at t = " << t;
    if (id == 0) id = movers[0].id;
    EXPECT_EQ(movers[0].id, id) << "at t = " << t;
    EXPECT_LT(horizontalNorm(movers[0].centerAt(t) - centre), 0.6) << "at t = " << t;
    EXPECT_NEAR(movers[0].velocity_mps.y(), 1.5, 0.4) << "at t = " << t;
  }
  EXPECT_GE(merged_scans, 5) << "the scene must merge the two for a while";
}
