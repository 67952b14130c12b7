// The whole loop over a real roscore (started by each test on its own port): the simulator as
// a ROS node (mavplan_ros sim-node) <-> `mavplan fly` with mavplan::RosDrone. Forest_moving to
// the goal with 0 collisions and the command topic at 15 Hz; an odometry dropout mid-flight
// hovers within one command period and the flight resumes, and so does a scan dropout, as the
// vehicle sees it on the wire; no master and a malformed sim-node option are clear exit-2 errors.
#include "ros_fixture.hpp"
#include "ros_node.hpp"
#include "test_helpers.hpp"

#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

namespace {

// Under a sanitizer the simulator node cannot keep real time (the ASan run published 181 of
// ~500 scans in 50 s), so the flight's outcome (goal, collisions, scans) is not the test's there:
// the sanitizer watches memory and threads through the same flight, and exit codes still count.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kOutcomeChecked = false;
#else
constexpr bool kOutcomeChecked = true;
#endif

using mavplan::test::Child;
using mavplan::test::RosMaster;
using mavplan::test::runCli;

std::string outDir(const std::string& name) {
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/ros_" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) return nlohmann::json();
  return nlohmann::json::parse(f, nullptr, false);
}

std::vector<std::vector<double>> readCsv(const std::string& path, std::size_t columns) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(f, line)) {
    std::stringstream s(line);
    std::vector<double> row;
    std::string cell;
    while (row.size() < columns && std::getline(s, cell, ',')) row.push_back(std::atof(cell.c_str()));
    rows.push_back(row);
  }
  return rows;
}

// From the flight record's commands.csv (t_s, vx, vy, vz, yaw_rate, state, hold; state is text,
// so t and hold are read apart): the first hold at or after `from_s`, from it, and whether the
// flight moved on (no hold) after the gap of `gap_s` plus a second.
struct Hold {
  std::optional<double> after_s;
  bool resumed = false;
};
Hold holdAfter(const std::string& commands_csv, double from_s, double gap_s) {
  std::ifstream f(commands_csv);
  std::string line;
  std::getline(f, line);
  Hold h;
  while (std::getline(f, line)) {
    const double t_s = std::atof(line.c_str());
    const bool hold = line.back() == '1';
    if (t_s < from_s) continue;
    if (!h.after_s && hold) h.after_s = t_s - from_s;
    if (h.after_s && t_s > from_s + gap_s + 1.0 && !hold) h.resumed = true;
  }
  return h;
}

Child simNode(const std::string& dir, const std::vector<std::string>& sets = {},
              const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv{std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan_ros",
                                "sim-node",
                                std::string(MAVPLAN_SOURCE_DIR) + "/config/sim_worlds/forest_moving.yaml",
                                "--seed",
                                "0",
                                "--out",
                                dir};
  for (const std::string& s : sets) argv.insert(argv.end(), {"--set", s});
  argv.insert(argv.end(), extra.begin(), extra.end());
  return Child(argv, dir + "/sim_node.log");
}

std::string flyArgs(const std::string& dir) {
  return "fly " + std::string(MAVPLAN_SOURCE_DIR) + "/config/missions/forest_moving_ros.yaml --quiet --out " +
         dir + "/fly";
}

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The vehicle's side of the wire: receipt times (steady clock) of the commands on
// /mavplan/cmd_vel and whether each was a hover (zero velocity and yaw rate), of the scans on
// /mavplan/points when asked, and what the visualisation topics carried.
struct CommandListener {
  std::mutex mutex;
  std::vector<double> times_s;
  std::vector<double> stamps_s;  // the commands' header stamps (ROS time: /clock under sim time)
  std::vector<bool> hover;
  std::vector<double> cloud_times_s;
  std::vector<double> cloud_stamps_s;  // their header stamps (ROS time)
  std::size_t online_paths = 0, projected_paths = 0, map_markers = 0, map_cubes = 0;
  ros::Subscriber sub, online_sub, projected_sub, map_sub, cloud_sub;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> nh;
  explicit CommandListener(bool clouds = false) {
    mavplan::ros1::ensureRosNode("mavplan_test_listener", 10.0);
    nh = std::make_unique<ros::NodeHandle>();
    nh->setCallbackQueue(&queue);
    sub = nh->subscribe<geometry_msgs::TwistStamped>(
        "/mavplan/cmd_vel", 100, [this](const geometry_msgs::TwistStamped::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          times_s.push_back(steadyNow());
          stamps_s.push_back(m->header.stamp.toSec());
          hover.push_back(m->twist.linear.x == 0 && m->twist.linear.y == 0 && m->twist.linear.z == 0 &&
                          m->twist.angular.z == 0);
        });
    if (clouds)
      cloud_sub = nh->subscribe<sensor_msgs::PointCloud2>(
          "/mavplan/points", 2, [this](const sensor_msgs::PointCloud2::ConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex);
            cloud_times_s.push_back(steadyNow());
            cloud_stamps_s.push_back(m->header.stamp.toSec());
          });
    online_sub =
        nh->subscribe<nav_msgs::Path>("/mavplan/viz/online", 10, [this](const nav_msgs::Path::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          online_paths += !m->poses.empty();
        });
    projected_sub = nh->subscribe<nav_msgs::Path>("/mavplan/viz/projected", 10,
                                                  [this](const nav_msgs::Path::ConstPtr& m) {
                                                    std::lock_guard<std::mutex> lock(mutex);
                                                    projected_paths += !m->poses.empty();
                                                  });
    map_sub = nh->subscribe<visualization_msgs::MarkerArray>(
        "/mavplan/viz/map", 10, [this](const visualization_msgs::MarkerArray::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          ++map_markers;
          for (const auto& marker : m->markers) map_cubes = std::max(map_cubes, marker.points.size());
        });
    spinner = std::make_unique<ros::AsyncSpinner>(1, &queue);
    spinner->start();
  }
  ~CommandListener() {
    spinner->stop();
    for (ros::Subscriber* s : {&sub, &online_sub, &projected_sub, &map_sub, &cloud_sub}) s->shutdown();
  }
};

TEST(RosFlight, NoMasterIsAClearErrorNamingRosMasterUri) {
  const std::string uri = "http://127.0.0.1:" + std::to_string(mavplan::test::freePort());
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  const std::string dir = outDir("no_master");
  const auto run = runCli(flyArgs(dir));
  EXPECT_EQ(run.status, 2) << run.all();
  EXPECT_NE(run.err.find("no ROS master at ROS_MASTER_URI=" + uri), std::string::npos) << run.err;
}

TEST(RosFlight, ForestMovingOverRosReachesTheGoalWithCommandsAt15Hz) {
  RosMaster master;
  ASSERT_TRUE(master.waitUp()) << "roscore did not come up";
  const std::string dir = outDir("forest_moving");
  Child sim = simNode(dir);
  // The command probe (mavplan_ros command-probe): the stream received in a process of its own.
  Child probe({std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan_ros", "command-probe", "--out", dir},
              dir + "/command_probe.log");
  CommandListener listener;
  const auto fly = runCli(flyArgs(dir));
  EXPECT_EQ(sim.stop(10.0), 0);
  EXPECT_EQ(probe.stop(10.0), 0);
  const nlohmann::json summary = readJson(dir + "/fly/summary.json");
  const nlohmann::json truth = readJson(dir + "/sim_summary.json");
  const nlohmann::json probed = readJson(dir + "/command_probe.json");
  ASSERT_TRUE(summary.is_object()) << fly.all();
  ASSERT_TRUE(truth.is_object()) << "no sim_summary.json";
  EXPECT_TRUE(fly.status == 0 || (!kOutcomeChecked && fly.status == 1)) << fly.all();  // 1: a contact
  if (kOutcomeChecked) {
    EXPECT_TRUE(summary["reached_goal"].get<bool>()) << summary.dump(2);
    EXPECT_EQ(truth["collisions"].get<int>(), 0) << truth.dump(2);
    EXPECT_GT(summary["clouds"].get<int>(), 100);
  }
  EXPECT_EQ(summary["drone_counters"]["clouds_dropped_malformed"].get<int>(), 0);
  // The stream as a subscriber sees it, from arming to the end.
  std::vector<double> t;
  {
    std::lock_guard<std::mutex> lock(listener.mutex);
    t = listener.times_s;
  }
  ASSERT_GT(t.size(), 300u);
  const double rate_hz = (t.size() - 1) / (t.back() - t.front());
  std::vector<double> deviation_ms;
  for (std::size_t i = 1; i < t.size(); ++i)
    deviation_ms.push_back(1e3 * std::abs(t[i] - t[i - 1] - 1.0 / 15.0));
  std::sort(deviation_ms.begin(), deviation_ms.end());
  std::cout << "ROSFIGURES|command_rate_hz " << rate_hz << "|interval deviation p99 ms "
            << deviation_ms[deviation_ms.size() * 99 / 100] << "|replan latency p99 ms "
            << summary["replan_latency_ms"]["p99"] << "\n";
  EXPECT_NEAR(rate_hz, 15.0, 1.0);
  // The probe saw the same stream: every command the listener saw (it may have started a
  // moment earlier or later), at the same rate, with the jitter figures written.
  ASSERT_TRUE(probed.is_object()) << "no command_probe.json";
  EXPECT_NEAR(probed["commands_received"].get<double>(), static_cast<double>(t.size()), 5.0)
      << probed.dump(2);
  EXPECT_NEAR(probed["command_rate_hz"].get<double>(), 15.0, 1.0) << probed.dump(2);
  EXPECT_TRUE(probed["command_interval_deviation_ms"]["p99"].is_number()) << probed.dump(2);
  // The visualisation topics (viz_rate_hz 2 for a ~50 s flight): paths, replans and the map.
  if (!kOutcomeChecked) return;
  std::lock_guard<std::mutex> lock(listener.mutex);
  EXPECT_GT(listener.online_paths, 40u);
  EXPECT_GE(listener.projected_paths, static_cast<std::size_t>(summary["replans"].get<int>() > 0 ? 1 : 0));
  EXPECT_GT(listener.map_markers, 40u);
  EXPECT_GT(listener.map_cubes, 10u);  // trunks within the avoid zone
}

TEST(RosFlight, AnOdometryDropoutOverRosHoversWithinOneCommandPeriodAndResumes) {
  RosMaster master;
  ASSERT_TRUE(master.waitUp()) << "roscore did not come up";
  const std::string dir = outDir("odometry_dropout");
  Child sim = simNode(dir, {"fault_odometry_dropout_at_s=12", "fault_odometry_dropout_s=2"});
  const auto fly = runCli(flyArgs(dir));
  EXPECT_EQ(sim.stop(10.0), 0);
  const nlohmann::json summary = readJson(dir + "/fly/summary.json");
  const nlohmann::json truth = readJson(dir + "/sim_summary.json");
  ASSERT_TRUE(summary.is_object()) << fly.all();
  if (kOutcomeChecked) {
    EXPECT_TRUE(summary["reached_goal"].get<bool>()) << summary.dump(2);
    EXPECT_EQ(truth["collisions"].get<int>(), 0) << truth.dump(2);
  }
  // The gap as the executive saw it: the longest pause between odometry samples.
  const auto trajectory = readCsv(dir + "/fly/trajectory.csv", 1);
  double gap_start = 0, gap = 0;
  for (std::size_t i = 1; i < trajectory.size(); ++i)
    if (trajectory[i][0] - trajectory[i - 1][0] > gap) {
      gap = trajectory[i][0] - trajectory[i - 1][0];
      gap_start = trajectory[i - 1][0];
    }
  ASSERT_GT(gap, 1.5) << "no dropout seen";
  const auto [hover_s, resumed] = holdAfter(dir + "/fly/commands.csv", gap_start, gap);
  ASSERT_TRUE(hover_s) << "never hovered";
  std::cout << "ROSFIGURES|odometry gap " << gap << " s|hover " << *hover_s << " s after the last sample\n";
  // odometry_s (0.5 s) after the last sample, then within one command period (3 allowed on a
  // loaded machine; the measured figure is printed above).
  EXPECT_LE(*hover_s, 0.5 + (kOutcomeChecked ? 3.0 / 15.0 : 1.0));  // sanitized: as test_faults.cpp
  if (kOutcomeChecked) {
    EXPECT_TRUE(resumed);
  }
}

TEST(RosFlight, AScanDropoutOverRosHoversWithinOneCommandPeriodAndResumes) {
  RosMaster master;
  ASSERT_TRUE(master.waitUp()) << "roscore did not come up";
  const std::string dir = outDir("cloud_dropout");
  // 12 s of simulated time is mid-flight (take-off ends near 4 s); forest_moving_ros.yaml's
  // timeouts.clouds_s is 1.5 s.
  Child sim = simNode(dir, {"fault_cloud_dropout_at_s=12", "fault_cloud_dropout_s=3"});
  CommandListener listener(true);
  const auto fly = runCli(flyArgs(dir));
  EXPECT_EQ(sim.stop(10.0), 0);
  const nlohmann::json summary = readJson(dir + "/fly/summary.json");
  const nlohmann::json truth = readJson(dir + "/sim_summary.json");
  ASSERT_TRUE(summary.is_object()) << fly.all();
  if (kOutcomeChecked) {
    EXPECT_TRUE(summary["reached_goal"].get<bool>()) << summary.dump(2);
    EXPECT_EQ(truth["collisions"].get<int>(), 0) << truth.dump(2);
  }
  // The dropout as the wire carried it: the longest pause between scans, and the last scan's
  // stamp on the flight record's clock (RosDrone reports the ROS time at which it reads 0).
  std::lock_guard<std::mutex> lock(listener.mutex);
  const std::vector<double>& clouds = listener.cloud_times_s;
  std::size_t last = 0;
  for (std::size_t i = 1; i < clouds.size(); ++i)
    if (clouds[i] - clouds[i - 1] > clouds[last + 1] - clouds[last]) last = i - 1;
  ASSERT_GT(clouds.size(), 10u);
  const double gap = clouds[last + 1] - clouds[last];
  ASSERT_GT(gap, 2.5) << "no dropout seen in " << clouds.size() << " scans";
  const double origin_s = 1e-9 * summary["drone_counters"]["clock_origin_ros_ns"].get<double>();
  const double last_scan_s = listener.cloud_stamps_s[last] - origin_s;
  const auto [hover_s, resumed] = holdAfter(dir + "/fly/commands.csv", last_scan_s, gap);  // as in process
  ASSERT_TRUE(hover_s) << "never hovered";
  // And the vehicle's side: the stream brakes to zero velocity and moves again.
  std::optional<double> stopped_s;
  bool moving_again = false;
  for (std::size_t i = 0; i < listener.times_s.size(); ++i) {
    if (listener.times_s[i] < clouds[last]) continue;
    if (!stopped_s && listener.hover[i]) stopped_s = listener.times_s[i] - clouds[last];
    if (stopped_s && listener.times_s[i] > clouds[last] + gap + 1.0 && !listener.hover[i])
      moving_again = true;
  }
  std::cout << "ROSFIGURES|scan gap " << gap << " s|hover " << *hover_s << " s after the last scan|stopped "
            << (stopped_s ? *stopped_s : -1.0) << " s after it on the wire\n";
  // clouds_s (1.5 s) after the last scan, then within one command period (3 allowed on a loaded
  // machine; the measured figure is printed above). Sanitized, the simulator node and the
  // pipeline fall seconds behind (the ASan run's dropout looked 5.6 s long): 2 s allowed.
  EXPECT_LE(*hover_s, 1.5 + (kOutcomeChecked ? 3.0 / 15.0 : 2.0));
  EXPECT_TRUE(stopped_s) << "the stream never commanded zero velocity";
  if (kOutcomeChecked) {
    // Not before the timeout: the hover is the scans' absence. (Sanitized, the simulator node
    // falls behind real time and stale odometry may hold first: the TSan run held at 0.55 s.)
    EXPECT_GE(*hover_s, 1.5 - 0.1);
    EXPECT_TRUE(resumed);
    EXPECT_TRUE(moving_again);
  }
}

TEST(RosFlight, AMalformedSimNodeOptionIsAClearErrorBeforeAnyMaster) {
  // No master on this port: the options are checked before the node looks for one.
  const std::string uri = "http://127.0.0.1:" + std::to_string(mavplan::test::freePort());
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  const std::string dir = outDir("sim_node_options");
  for (const auto& [set, expected] : std::vector<std::pair<std::string, std::string>>{
           {"fault_cloud_dropout_s", "--set fault_cloud_dropout_s: expected KEY=VALUE"},
           {"=3", "--set =3: expected KEY=VALUE"},
           {"no_such_param=1", "no_such_param"},
           {"fault_cloud_dropout_s=-5", "fault_cloud_dropout_s"}}) {
    Child node = simNode(dir, {set});
    const int status = node.wait(30.0);
    std::ifstream log(dir + "/sim_node.log");
    const std::string text((std::istreambuf_iterator<char>(log)), {});
    EXPECT_EQ(status, 2) << set << ": " << text;
    EXPECT_NE(text.find(expected), std::string::npos) << set << ": " << text;
    EXPECT_EQ(text.find("ROS_MASTER_URI"), std::string::npos) << set << ": " << text;
  }
}

TEST(RosFlight, TheCommandProbeWithoutAMasterOrWithABadOptionIsAClearError) {
  const std::string uri = "http://127.0.0.1:" + std::to_string(mavplan::test::freePort());
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  const std::string dir = outDir("command_probe_errors");
  const std::string exe = std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan_ros";
  auto run = [&](std::vector<std::string> argv) {
    Child probe(argv, dir + "/probe.log");
    const int status = probe.wait(30.0);
    std::ifstream log(dir + "/probe.log");
    return std::make_pair(status, std::string((std::istreambuf_iterator<char>(log)), {}));
  };
  // No master: exit 2 naming ROS_MASTER_URI, and no JSON left behind.
  const auto [status, text] = run({exe, "command-probe", "--out", dir});
  EXPECT_EQ(status, 2) << text;
  EXPECT_NE(text.find("ROS_MASTER_URI=" + uri), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(dir + "/command_probe.json"));
  // A bad option is refused by name before any master is looked for.
  const auto [bad_status, bad_text] = run({exe, "command-probe", "--rt-priority", "200"});
  EXPECT_EQ(bad_status, 2) << bad_text;
  EXPECT_NE(bad_text.find("--rt-priority"), std::string::npos) << bad_text;
  EXPECT_EQ(bad_text.find("ROS_MASTER_URI"), std::string::npos) << bad_text;
}

double rateHz(const std::vector<double>& t) { return (t.size() - 1) / (t.back() - t.front()); }

TEST(RosFlight, AtTwiceRealTimeOnSimTimeTheFlightKeepsItsRatesInSimulatedSeconds) {
  RosMaster master;
  ASSERT_TRUE(master.waitUp()) << "roscore did not come up";
  // Set before any node starts, as a launch file does; the sim node sets it too.
  ASSERT_EQ(std::system("/usr/bin/python3 /usr/bin/rosparam set /use_sim_time true"), 0);
  const std::string dir = outDir("sim_time");
  Child sim = simNode(dir, {}, {"--speed", "2"});
  CommandListener listener;
  const auto wall0 = steadyNow();
  const auto fly = runCli(flyArgs(dir));
  const double fly_wall_s = steadyNow() - wall0;
  EXPECT_EQ(sim.stop(10.0), 0);
  const nlohmann::json summary = readJson(dir + "/fly/summary.json");
  const nlohmann::json truth = readJson(dir + "/sim_summary.json");
  ASSERT_TRUE(summary.is_object()) << fly.all();
  ASSERT_TRUE(truth.is_object()) << "no sim_summary.json";
  EXPECT_TRUE(truth["sim_time"].get<bool>());
  EXPECT_NEAR(truth["simulated_s"].get<double>() / truth["wall_s"].get<double>(), 2.0, 0.05);
  std::vector<double> wall, stamps;
  {
    std::lock_guard<std::mutex> lock(listener.mutex);
    wall = listener.times_s;
    stamps = listener.stamps_s;
  }
  ASSERT_GT(wall.size(), 100u);
  std::cout << "ROSFIGURES|flight " << summary["flight_time_s"] << " simulated s in " << fly_wall_s
            << " wall s|commands " << rateHz(stamps) << " Hz by their stamps, " << rateHz(wall)
            << " Hz of wall time|sim node " << truth["command_rate_hz"] << " Hz simulated\n";
  // The flight's record is in simulated seconds: it lasted about twice the wall time it took.
  EXPECT_GT(summary["flight_time_s"].get<double>(), 1.5 * (fly_wall_s - 8.0)) << fly_wall_s;
  // The stream is 15 Hz of simulated time (its stamps, and as the simulator received it) and
  // so about 30 Hz of wall time.
  EXPECT_NEAR(rateHz(stamps), 15.0, 1.0);
  EXPECT_NEAR(truth["command_rate_hz"].get<double>(), 15.0, 1.0);
  if (!kOutcomeChecked) return;
  EXPECT_NEAR(rateHz(wall), 30.0, 3.0);
  EXPECT_TRUE(summary["reached_goal"].get<bool>()) << summary.dump(2);
  EXPECT_EQ(truth["collisions"].get<int>(), 0) << truth.dump(2);
}

}  // namespace
