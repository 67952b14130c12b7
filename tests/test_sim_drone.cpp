// mavplan::SimDrone end to end: its sim thread, the platform state machine, velocity tracking,
// the command timeout, ground truth, the world sketch, and loading it as a plugin. Simulated
// time runs fast (real_time_factor) and every wait is on the simulated clock's schedule; no
// assertion depends on wall-clock timing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/sim/sim_drone.hpp>
#include <mutex>
#include <thread>
#include <vector>

namespace {

using namespace mavplan;
using namespace mavplan::sim;

SimDroneConfig fastConfig() {
  SimDroneConfig c;
  c.real_time_factor = 10.0;
  c.lidar.azimuth_resolution_deg = 10.0;  // 576 rays: cheap
  c.lidar.range_noise_m = 0.0;
  c.takeoff_speed_mps = 2.0;
  // Generous, so a test thread delayed by a loaded machine does not trip the hover fallback
  // (200 ms wall at factor 10); the timeout test sets its own.
  c.command_timeout_s = 2.0;
  return c;
}

// Sleeps until `drone`'s clock reads `t_s`.
void sleepUntilSim(const DroneInterface& drone, double t_s) {
  std::this_thread::sleep_until(drone.clock()->wallTimeAt(t_s));
}

// Sends `v` at 20 Hz sim time for `duration_s` simulated seconds.
void fly(DroneInterface& drone, const Vec3& v, double duration_s, double yaw_rate = 0.0) {
  const double t0 = drone.clock()->now_s();
  for (double t = t0; t < t0 + duration_s; t += 0.05) {
    VelocityCommand cmd;
    cmd.stamp_s = drone.clock()->now_s();
    cmd.velocity_mps = v;
    cmd.yaw_rate_rps = yaw_rate;
    EXPECT_TRUE(drone.sendVelocity(cmd));
    sleepUntilSim(drone, t + 0.05);
  }
}

TEST(SimDrone, CommandsRefusedUnlessFlying) {
  SimDrone drone(fastConfig(), World{});
  VelocityCommand cmd;
  cmd.velocity_mps = Vec3(1, 0, 0);
  EXPECT_FALSE(drone.sendVelocity(cmd));  // disarmed
  EXPECT_FALSE(drone.takeOff(2.0));       // disarmed
  ASSERT_TRUE(drone.arm());
  EXPECT_FALSE(drone.sendVelocity(cmd));  // landed
  EXPECT_FALSE(drone.takeOff(2.0));       // the sim thread is not running yet
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  drone.start();
  EXPECT_FALSE(drone.takeOff(-1.0));  // below the ground
  ASSERT_TRUE(drone.takeOff(2.0));
  EXPECT_EQ(drone.state(), PlatformState::Flying);
  EXPECT_NEAR(drone.trueState().position.z(), 2.0, 0.06);
  EXPECT_TRUE(drone.sendVelocity(cmd));
  cmd.velocity_mps.x() = NAN;
  EXPECT_FALSE(drone.sendVelocity(cmd));  // the backend refuses non-finite commands
  ASSERT_TRUE(drone.land());
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_NEAR(drone.trueState().position.z(), 0.0, 1e-9);
  cmd.velocity_mps.x() = 1.0;
  EXPECT_FALSE(drone.sendVelocity(cmd));
  drone.emergencyStop();
  EXPECT_FALSE(drone.sendVelocity(cmd));
  drone.stop();
}

TEST(SimDrone, TracksVelocityThenBrakesWhenCommandsStop) {
  SimDroneConfig c = fastConfig();
  c.vehicle.max_accel_mps2 = 2.0;
  c.command_timeout_s = 0.5;
  SimDrone drone(c, World{});
  std::mutex m;
  std::vector<Odometry> odometry;
  drone.setOdometryCallback([&](const Odometry& o) {
    std::lock_guard<std::mutex> lock(m);
    odometry.push_back(o);
  });
  drone.start();
  ASSERT_TRUE(drone.arm());
  ASSERT_TRUE(drone.takeOff(2.0));
  const double t_cmd = drone.clock()->now_s();
  fly(drone, Vec3(1.5, 0, 0), 3.0, 0.5);
  const VehicleState cruising = drone.trueState();
  EXPECT_NEAR(cruising.velocity_mps.x(), 1.5, 0.05);
  EXPECT_NEAR(cruising.velocity_mps.y(), 0.0, 1e-6);
  EXPECT_NEAR(cruising.yaw_rate_rps, 0.5, 0.02);
  // No more commands: after the timeout it brakes to a hover.
  sleepUntilSim(drone, drone.clock()->now_s() + c.command_timeout_s + 2.5);
  const VehicleState hovering = drone.trueState();
  EXPECT_LT(hovering.velocity_mps.norm(), 0.02);
  EXPECT_NEAR(hovering.yaw_rate_rps, 0.0, 0.02);
  EXPECT_NEAR(hovering.position.z(), 2.0, 0.06);
  drone.stop();

  std::lock_guard<std::mutex> lock(m);
  // 15 Hz on the sim clock: at most one message per 1/15 s slot (late ones are skipped, never
  // queued), so the count over the span is bounded by the rate.
  ASSERT_GT(odometry.size(), 20u);
  const double span_s = odometry.back().stamp_s - odometry.front().stamp_s;
  EXPECT_LE(double(odometry.size()), 15.0 * span_s + 2.0);
  EXPECT_GE(double(odometry.size()), 0.5 * 15.0 * span_s);
  for (std::size_t i = 1; i < odometry.size(); ++i) {
    const Odometry &a = odometry[i - 1], &b = odometry[i];
    EXPECT_GT(b.stamp_s, a.stamp_s);
    // The acceleration limit, seen through odometry.
    if (a.stamp_s > t_cmd) {
      EXPECT_LE((b.velocity_mps - a.velocity_mps).norm() / (b.stamp_s - a.stamp_s), 2.0 + 1e-6);
    }
  }
}

TEST(SimDrone, FlyingIntoABoxIsACollision) {
  World w;
  Shape b;
  b.type = Shape::Type::Box;
  b.center = Vec3(4, 0, 2);
  b.size_m = Vec3(4, 4, 4);  // x from 2 to 6: the flight below ends inside it
  w.static_obstacles.push_back(b);
  SimDroneConfig c = fastConfig();
  c.vehicle.max_accel_mps2 = 5.0;
  SimDrone drone(c, w);
  std::atomic<int> clouds{0};
  std::atomic<bool> wall_seen{false};
  drone.setCloudCallback([&](const PointCloud& cloud, const Pose& sensor) {
    ++clouds;
    for (const auto& p : cloud.points) {
      const Vec3 q = sensor.position + sensor.orientation * p.cast<double>();
      if (std::abs(q.x() - 2.0) < 1e-3 && q.z() > 0.5) wall_seen = true;  // the box's near face
    }
  });
  drone.start();
  ASSERT_TRUE(drone.arm());
  ASSERT_TRUE(drone.takeOff(2.0));
  EXPECT_EQ(drone.groundTruth().collisions, 0u);
  EXPECT_GT(drone.groundTruth().min_clearance_m, 0.5);
  // Into the box (x from 2 to 6), however slowly the machine lets the commands go out.
  for (int i = 0; i < 40 && drone.trueState().position.x() < 3.5; ++i) fly(drone, Vec3(1.5, 0, 0), 0.5);
  ASSERT_GE(drone.trueState().position.x(), 3.5);
  fly(drone, Vec3(0, 0, 0), 1.0);  // stop inside it
  const GroundTruth truth = drone.groundTruth();
  EXPECT_GE(truth.collisions, 1u);
  EXPECT_LE(truth.clearance_m, 0.0);
  EXPECT_LE(truth.min_clearance_m, 0.0);
  drone.stop();
  EXPECT_GT(clouds.load(), 0);
  EXPECT_TRUE(wall_seen.load());
}

TEST(SimDrone, StopJoinsAndSilencesCallbacks) {
  SimDrone drone(fastConfig(), World{});
  std::atomic<int> calls{0};
  drone.setOdometryCallback([&](const Odometry&) { ++calls; });
  drone.setCloudCallback([&](const PointCloud&, const Pose&) { ++calls; });
  drone.stop();  // before start: harmless
  drone.start();
  drone.start();  // a second start does nothing
  sleepUntilSim(drone, drone.clock()->now_s() + 1.0);
  drone.stop();
  const int after_stop = calls.load();
  EXPECT_GT(after_stop, 0);
  drone.stop();  // idempotent
  sleepUntilSim(drone, drone.clock()->now_s() + 1.0);
  EXPECT_EQ(calls.load(), after_stop);
  EXPECT_FALSE(drone.takeOff(2.0));  // disarmed; and no sim thread either
}

TEST(SimDrone, EmergencyStopHovers) {
  SimDrone drone(fastConfig(), World{});
  drone.start();
  ASSERT_TRUE(drone.arm());
  ASSERT_TRUE(drone.takeOff(3.0));
  fly(drone, Vec3(1, 1, 0), 1.0);
  drone.emergencyStop();
  EXPECT_EQ(drone.state(), PlatformState::Emergency);
  VelocityCommand cmd;
  cmd.velocity_mps = Vec3(2, 0, 0);
  EXPECT_FALSE(drone.sendVelocity(cmd));
  sleepUntilSim(drone, drone.clock()->now_s() + 2.0);
  EXPECT_LT(drone.trueState().velocity_mps.norm(), 0.02);
  EXPECT_NEAR(drone.trueState().position.z(), 3.0, 0.06);
  EXPECT_FALSE(drone.land());  // emergency is final
}

TEST(SimDrone, WorldSketchRecordsMovingTracks) {
  World w;
  Shape cyl;
  cyl.type = Shape::Type::Cylinder;
  cyl.center = Vec3(4, 4, 2);
  cyl.radius_m = 0.3;
  cyl.height_m = 4;
  w.static_obstacles.push_back(cyl);
  MovingObstacle mo;
  mo.shape.type = Shape::Type::Box;
  mo.shape.size_m = Vec3(1, 1, 1);
  mo.motion.pattern = Motion::Pattern::Circle;
  mo.motion.center = Vec3(0, 0, 2);
  mo.motion.radius_m = 3.0;
  mo.motion.speed_mps = 1.0;
  w.moving_obstacles.push_back(mo);
  SimDrone drone(fastConfig(), w);
  drone.start();
  sleepUntilSim(drone, drone.clock()->now_s() + 2.0);
  const WorldSketch sketch = drone.worldSketch();
  drone.stop();
  ASSERT_EQ(sketch.static_obstacles.size(), 1u);
  EXPECT_EQ(sketch.static_obstacles[0].type, WorldSketch::Shape::Type::Cylinder);
  EXPECT_DOUBLE_EQ(sketch.static_obstacles[0].radius_m, 0.3);
  ASSERT_EQ(sketch.moving_obstacles.size(), 1u);
  EXPECT_EQ(sketch.moving_obstacles[0].type, WorldSketch::Shape::Type::Box);
  EXPECT_NEAR((sketch.moving_obstacles[0].center - Vec3(0, 0, 2)).norm(), 3.0, 1e-9);  // on its circle
  ASSERT_EQ(sketch.moving_tracks.size(), 1u);
  EXPECT_GE(sketch.moving_tracks[0].size(), 10u);  // 2 s at one point per 0.1 s
  for (const Vec3& p : sketch.moving_tracks[0]) EXPECT_NEAR((p - Vec3(0, 0, 2)).norm(), 3.0, 1e-9);
}

// The first `n` odometry positions of a landed drone (its true position is constant).
std::vector<Vec3> landedOdometry(std::uint64_t seed, std::size_t n) {
  SimDroneConfig c = fastConfig();
  c.seed = seed;
  c.lidar_enabled = false;
  c.odometry_position_noise_m = 0.1;
  c.start_position = Vec3(1, 2, 0);
  SimDrone drone(c, World{});
  std::mutex m;
  std::condition_variable cv;
  std::vector<Vec3> positions;
  drone.setOdometryCallback([&](const Odometry& o) {
    std::lock_guard<std::mutex> lock(m);
    if (positions.size() < n) positions.push_back(o.pose.position);
    cv.notify_all();
  });
  drone.start();
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return positions.size() >= n; });
  }
  drone.stop();
  return positions;
}

TEST(SimDrone, OdometryNoiseIsSeeded) {
  const std::size_t n = 60;
  const std::vector<Vec3> a = landedOdometry(5, n), b = landedOdometry(5, n), c = landedOdometry(6, n);
  ASSERT_EQ(a.size(), n);
  double sum_sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_NE(a[i], c[i]);
    sum_sq += (a[i] - Vec3(1, 2, 0)).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sum_sq / (3.0 * n)), 0.1, 0.03);  // the configured std dev per axis
}

TEST(SimDrone, LoadsThroughThePluginCatalog) {
  PluginCatalog catalog({std::string(MAVPLAN_BINARY_DIR) + "/lib/mavplan/plugins"});
  const PluginEntry& entry = catalog.find(PluginKind::Drone, "mavplan::SimDrone");
  const std::string world = std::string(MAVPLAN_SOURCE_DIR) + "/config/sim_worlds/forest_moving.yaml";
  const ConfigNode params =
      ConfigNode::parse("world_file: " + world +
                        "\nseed: 4\nreal_time_factor: 10\nlidar_azimuth_resolution_deg: 5\n"
                        "start_x_m: 0\nstart_yaw_deg: 0\n");
  std::shared_ptr<DroneInterface> drone = makeDrone(entry, readPluginParams(params, entry.cls->params));
  std::mutex m;
  std::condition_variable cv;
  std::size_t points = 0;
  drone->setCloudCallback([&](const PointCloud& cloud, const Pose&) {
    std::lock_guard<std::mutex> lock(m);
    points = cloud.points.size();
    cv.notify_all();
  });
  drone->start();
  ASSERT_TRUE(drone->arm());
  ASSERT_TRUE(drone->takeOff(2.0));
  EXPECT_DOUBLE_EQ(drone->clock()->realTimeFactor(), 10.0);
  {
    // A scan at 2 m sees the ground and trees. (The wait's bound only guards against a hang.)
    std::unique_lock<std::mutex> lock(m);
    points = 0;
    EXPECT_TRUE(cv.wait_for(lock, std::chrono::seconds(60), [&] { return points > 0; }));
  }
  // The simulator's truth, discovered as the mission runner does (a real vehicle has none).
  const auto* truth = dynamic_cast<const SimulationTruth*>(drone.get());
  ASSERT_NE(truth, nullptr);
  const WorldSketch sketch = truth->worldSketch();
  EXPECT_EQ(sketch.moving_obstacles.size(), 3u);
  EXPECT_GT(sketch.static_obstacles.size(), 50u);
  EXPECT_EQ(truth->groundTruth().collisions, 0u);
  drone->stop();
  drone.reset();  // before the catalog and its libraries

  // Bad parameters name the key; a bad world file names its line.
  EXPECT_THROW(readPluginParams(ConfigNode::parse("lidar_rate: 5\n"), entry.cls->params), ConfigError);
  EXPECT_THROW(readPluginParams(ConfigNode::parse("real_time_factor: 0\n"), entry.cls->params), ConfigError);
  const std::string bad =
      std::string(MAVPLAN_TEST_DATA_DIR) + "/sim_bad_plugin_world_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(bad) << "bounds: {min: [0, 0, 0], max: [1, 1, 1]}\nobstacles: [{type: box}]\n";
  try {
    makeDrone(entry, readPluginParams(ConfigNode::parse("world_file: " + bad + "\n"), entry.cls->params));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":2:"), std::string::npos) << e.what();
  }
}

}  // namespace

// A take-off above the world's ceiling is refused at once (the vehicle stays landed), not
// climbed toward for hours.
TEST(SimDrone, TakeOffAboveTheWorldsCeilingIsRefused) {
  World world;  // bounds z up to 20 m
  SimDrone drone(fastConfig(), world);
  drone.start();
  ASSERT_TRUE(drone.arm());
  EXPECT_FALSE(drone.takeOff(world.bounds.max.z() + 1.0));
  EXPECT_EQ(drone.state(), PlatformState::Landed);
  EXPECT_TRUE(drone.takeOff(2.0));  // a sane altitude still works
  drone.stop();
}
