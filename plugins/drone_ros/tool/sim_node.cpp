// `mavplan_ros sim-node WORLD.yaml`: the built-in simulator (SimDrone) as a ROS node, so the
// whole loop runs across a real roscore as it would on a vehicle. Serves the `plain` preset's
// names: /mavplan/points (PointCloud2, frame velodyne), /mavplan/odom (nav_msgs/Odometry,
// world -> base_link, twist in base_link), TF world -> base_link and world -> velodyne,
// /mavplan/collisions (std_msgs/UInt32, latched), takes /mavplan/cmd_vel (TwistStamped, world
// frame) and offers /mavplan/{arm,takeoff,land,emergency} (std_srvs/Trigger). With --sim-time
// (or --speed other than 1) it also publishes /clock, and every stamp is simulated time.
#include "sim_node.hpp"

#include "../src/cloud_codec.hpp"
#include "../src/realtime.hpp"
#include "../src/ros_node.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/json_number.hpp>
#include <mavplan/sim/sim_drone.hpp>
#include <mavplan/stats.hpp>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/UInt32.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

namespace mavplan::ros1 {

namespace {

constexpr int kWorldNice = 10;
std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

geometry_msgs::TransformStamped transformMsg(const Pose& p, const ros::Time& stamp, const std::string& parent,
                                             const std::string& child) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = p.position.x();
  t.transform.translation.y = p.position.y();
  t.transform.translation.z = p.position.z();
  t.transform.rotation.w = p.orientation.w();
  t.transform.rotation.x = p.orientation.x();
  t.transform.rotation.y = p.orientation.y();
  t.transform.rotation.z = p.orientation.z();
  return t;
}

}  // namespace

int runSimNode(const SimNodeOptions& o) {
  // The SimDrone's params from YAML text, so every value goes through its declared checks.
  std::ostringstream yaml;
  yaml << "world_file: \"" << o.world << "\"\nseed: " << o.seed << "\nreal_time_factor: " << o.speed << "\n";
  for (const std::string& kv : o.set) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + kv + ": expected KEY=VALUE");
    yaml << kv.substr(0, eq) << ": " << kv.substr(eq + 1) << "\n";
  }
  const ParamValues params =
      readPluginParams(ConfigNode::parse(yaml.str(), "sim-node options"), sim::simDroneParamSpecs());
  const bool sim_time = o.sim_time || o.speed != 1.0;
  // roscpp's threads (the poll thread reads the command socket) inherit the scheduling of the
  // thread that starts the node: real-time for them, then normal again for everything else.
  const std::string rt_why = useRealTimePriority(o.rt_priority);
  ensureRosNode(o.node_name, o.master_timeout_s);
  useNormalPriority();
  if (!rt_why.empty())
    std::cerr << "mavplan_ros sim-node: warning: commands are received at normal priority (" << rt_why
              << ")\n";
  // This node is the simulation, so it decides the master's clock: /use_sim_time follows its
  // mode (nodes read it when they start: start this node first). It never reads ros::Time::now()
  // itself, which would wait on the /clock it publishes.
  ros::param::set("/use_sim_time", sim_time);
  sim::SimDrone sim(params);

  ros::NodeHandle nh;
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/mavplan/odom", 10);
  ros::Publisher cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("/mavplan/points", 2);
  ros::Publisher collisions_pub = nh.advertise<std_msgs::UInt32>("/mavplan/collisions", 1, true);
  tf2_ros::TransformBroadcaster tf;
  // Sim seconds -> ROS time: from the wall clock at the node's start at real time; under sim
  // time from kSimEpochS (a stamp of 0 would read as "not set").
  constexpr double kSimEpochS = 1.0;
  const double sim0 = sim.clock()->now_s();
  const ros::Time ros0 = sim_time ? ros::Time(kSimEpochS) : ros::Time(ros::WallTime::now().toSec());
  auto stampOf = [&](double t_s) { return ros0 + ros::Duration(std::max(0.0, t_s - sim0)); };
  ros::Publisher clock_pub;
  if (sim_time) clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);

  std::atomic<std::uint64_t> clouds{0}, odometry{0}, commands{0};
  // Receipt times of every command on the simulator's clock (the steady clock scaled by --speed):
  // the rate and jitter as the vehicle sees them, in simulated seconds.
  std::mutex receipts_mutex;
  std::vector<double> receipts_s;
  // Their stamps (set by the sender as it publishes) and receipt - stamp: which side's jitter.
  std::vector<double> command_stamps_s, command_latency_ms;
  sim.setOdometryCallback([&](const Odometry& od) {
    const ros::Time stamp = stampOf(od.stamp_s);
    nav_msgs::Odometry m;
    m.header.stamp = stamp;
    m.header.frame_id = o.world_frame;
    m.child_frame_id = "base_link";
    m.pose.pose.position.x = od.pose.position.x();
    m.pose.pose.position.y = od.pose.position.y();
    m.pose.pose.position.z = od.pose.position.z();
    m.pose.pose.orientation.w = od.pose.orientation.w();
    m.pose.pose.orientation.x = od.pose.orientation.x();
    m.pose.pose.orientation.y = od.pose.orientation.y();
    m.pose.pose.orientation.z = od.pose.orientation.z();
    const Vec3 v_body = od.pose.orientation.conjugate() * od.velocity_mps;  // nav_msgs: twist in child frame
    m.twist.twist.linear.x = v_body.x();
    m.twist.twist.linear.y = v_body.y();
    m.twist.twist.linear.z = v_body.z();
    m.twist.twist.angular.z = od.yaw_rate_rps;  // level flight: body z is world z
    odom_pub.publish(m);
    tf.sendTransform(transformMsg(od.pose, stamp, o.world_frame, "base_link"));
    ++odometry;
  });
  sim.setCloudCallback([&](const PointCloud& cloud, const Pose& sensor_pose) {
    const ros::Time stamp = stampOf(cloud.stamp_s);
    // The sensor's pose at exactly the cloud's stamp, sent first: a tf2 lookup at the stamp
    // then finds it without interpolating between odometry poses.
    tf.sendTransform(transformMsg(sensor_pose, stamp, o.world_frame, "velodyne"));
    sensor_msgs::PointCloud2 m = encodeCloud(cloud, "velodyne");
    m.header.stamp = stamp;
    cloud_pub.publish(m);
    ++clouds;
  });

  // Commands on a queue and thread of their own, over TCP without Nagle: their receipt times are
  // the stream's rate and jitter as the vehicle sees them, so nothing else may delay them.
  ros::CallbackQueue command_queue;
  ros::NodeHandle command_nh;
  command_nh.setCallbackQueue(&command_queue);
  ros::Subscriber cmd_sub = command_nh.subscribe<geometry_msgs::TwistStamped>(
      "/mavplan/cmd_vel", 5,
      [&](const geometry_msgs::TwistStamped::ConstPtr& m) {
        thread_local const bool real_time =
            useRealTimePriority(o.rt_priority).empty();  // this spinner's thread
        (void)real_time;
        {
          std::lock_guard<std::mutex> lock(receipts_mutex);
          receipts_s.push_back(sim.clock()->now_s());
          command_stamps_s.push_back(m->header.stamp.toSec());
          command_latency_ms.push_back(1e3 * (stampOf(receipts_s.back()).toSec() - m->header.stamp.toSec()));
        }
        VelocityCommand c;
        c.stamp_s = sim.clock()->now_s();
        c.velocity_mps = Vec3(m->twist.linear.x, m->twist.linear.y, m->twist.linear.z);
        c.yaw_rate_rps = m->twist.angular.z;
        if (c.velocity_mps.allFinite() && std::isfinite(c.yaw_rate_rps) && sim.sendVelocity(c)) ++commands;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  auto trigger = [&](const std::string& name, std::function<bool()> action) {
    return nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        "/mavplan/" + name, [name, action](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          res.success = action();
          res.message = name + (res.success ? " done" : " refused");
          return true;
        });
  };
  ros::ServiceServer arm = trigger("arm", [&] { return sim.arm(); });
  ros::ServiceServer takeoff = trigger("takeoff", [&] { return sim.takeOff(o.takeoff_altitude_m); });
  ros::ServiceServer land = trigger("land", [&] { return sim.land(); });
  ros::ServiceServer emergency = trigger("emergency", [&] {
    sim.emergencyStop();
    return true;
  });

  // Services block (take-off returns once airborne) while commands and odometry keep flowing.
  ros::AsyncSpinner spinner(4);
  spinner.start();
  ros::AsyncSpinner command_spinner(1, &command_queue);
  command_spinner.start();
  // /clock every 4 ms of wall time (Gazebo's default is 1 ms of simulated time): the ROS time
  // of every node on the master, so its resolution.
  std::atomic<bool> clock_stop{false};
  std::thread clock_thread;
  if (sim_time)
    clock_thread = std::thread([&] {
      while (!clock_stop) {
        rosgraph_msgs::Clock c;
        c.clock = stampOf(sim.clock()->now_s());
        clock_pub.publish(c);
        std::this_thread::sleep_for(std::chrono::milliseconds(4));
      }
    });
  // The simulated world (physics and the lidar's ray casting, SimDrone's thread) yields to the
  // vehicle's receiving side: on a real vehicle they are other hardware, so the command stream
  // as received must not wait for them. Linux nice values are per thread and inherited, and
  // raising one needs no privilege; this thread (and SimDrone's, started below) go to +10,
  // roscpp's and the spinners' threads, already running, stay at 0.
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kWorldNice) != 0)
    std::cerr << "mavplan_ros sim-node: warning: could not lower the simulator thread's priority\n";
  sim.start();
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, onSignal);
  std::cerr << "mavplan_ros sim-node: " << o.world << " on "
            << (std::getenv("ROS_MASTER_URI") ? std::getenv("ROS_MASTER_URI") : "") << " (Ctrl-C ends it)\n";
  std::uint32_t last_collisions = ~0u;
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop && ros::ok()) {
    const GroundTruth gt = sim.groundTruth();
    if (gt.collisions != last_collisions) {
      std_msgs::UInt32 c;
      c.data = last_collisions = static_cast<std::uint32_t>(gt.collisions);
      collisions_pub.publish(c);
    }
    if (o.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= o.duration_s)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  sim.stop();
  clock_stop = true;
  if (clock_thread.joinable()) clock_thread.join();
  command_spinner.stop();
  spinner.stop();
  const GroundTruth gt = sim.groundTruth();
  nlohmann::json j;
  j["world"] = o.world;
  j["collisions"] = gt.collisions;
  j["min_clearance_m"] = jsonNumber(gt.min_clearance_m);
  j["contacts"] = nlohmann::json::array();
  for (const auto& c : gt.contacts)
    j["contacts"].push_back({{"t_s", jsonNumber(c.t_s)}, {"obstacle", c.obstacle}});
  j["clouds_published"] = clouds.load();
  j["odometry_published"] = odometry.load();
  j["commands_taken"] = commands.load();
  j["speed"] = jsonNumber(o.speed);
  j["sim_time"] = sim_time;
  j["simulated_s"] = jsonNumber(sim.clock()->now_s() - sim0);
  j["wall_s"] = jsonNumber(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  {
    // Over the whole stream (from arming): intervals' deviation from the period the stream's
    // own rate implies.
    std::lock_guard<std::mutex> lock(receipts_mutex);
    if (receipts_s.size() > 2) {
      const double rate = (receipts_s.size() - 1) / (receipts_s.back() - receipts_s.front());
      std::vector<double> deviation_ms;
      for (std::size_t i = 1; i < receipts_s.size(); ++i)
        deviation_ms.push_back(1e3 * std::abs(receipts_s[i] - receipts_s[i - 1] - 1.0 / rate));
      const Percentiles d = percentiles(deviation_ms);
      j["command_rate_hz"] = jsonNumber(rate);
      j["command_interval_deviation_ms"] = {
          {"p50", jsonNumber(d.p50)}, {"p99", jsonNumber(d.p99)}, {"max", jsonNumber(d.max)}};
      // The same on the sender's stamps (its own pacing), and the transport's latency.
      std::vector<double> sent_ms;
      for (std::size_t i = 1; i < command_stamps_s.size(); ++i)
        sent_ms.push_back(1e3 * std::abs(command_stamps_s[i] - command_stamps_s[i - 1] - 1.0 / rate));
      const Percentiles sent = percentiles(sent_ms), latency = percentiles(command_latency_ms);
      j["command_stamp_interval_deviation_ms"] = {
          {"p50", jsonNumber(sent.p50)}, {"p99", jsonNumber(sent.p99)}, {"max", jsonNumber(sent.max)}};
      j["command_latency_ms"] = {{"p50", jsonNumber(latency.p50)},
                                 {"p99", jsonNumber(latency.p99)},
                                 {"max", jsonNumber(latency.max)}};
    }
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  j["cpu_s"] = usage.ru_utime.tv_sec + 1e-6 * usage.ru_utime.tv_usec + usage.ru_stime.tv_sec +
               1e-6 * usage.ru_stime.tv_usec;
  std::cout << j.dump() << "\n";
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    std::ofstream(o.out + "/sim_summary.json") << j.dump(2) << "\n";
    // Every command as received: its receipt on the simulator's clock, its stamp, the latency.
    std::lock_guard<std::mutex> lock(receipts_mutex);
    std::ofstream csv(o.out + "/commands_received.csv");
    csv << "received_s,stamp_s,latency_ms\n" << std::fixed << std::setprecision(6);
    for (std::size_t i = 0; i < receipts_s.size(); ++i)
      csv << receipts_s[i] << ',' << command_stamps_s[i] << ',' << command_latency_ms[i] << '\n';
  }
  return 0;
}

}  // namespace mavplan::ros1
