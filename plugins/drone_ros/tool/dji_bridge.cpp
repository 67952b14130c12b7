// `mavplan_ros dji-bridge`: what a DJI Onboard-SDK-ROS 3.8 vehicle lacks for RosDrone's `dji`
// preset. The DJI node publishes position, attitude and velocity on separate topics and its
// services are its own types, so this node
//   - publishes nav_msgs/Odometry on /dji_sdk/odometry at the rate of /dji_sdk/local_position
//     (50 Hz), with the latest attitude and velocity when they are at most max_skew_s older, and
//     the yaw rate from /dji_sdk/angular_velocity_fused (body rates, taken to the world frame) or,
//     when that topic is silent (broadcast telemetry), from consecutive attitudes;
//   - offers PREFIX/arm (obtain SDK control authority), PREFIX/takeoff (task 4), PREFIX/land
//     (task 6) and PREFIX/emergency (release control authority: the flight controller brakes
//     and holds position for the RC pilot, the one thing that works from any state) as
//     std_srvs/Trigger, answered from the DJI service's result, with a deadline.
#include "dji_bridge.hpp"

#include "../src/ros_node.hpp"

#include <mavplan/errors.hpp>

#include <dji_sdk/DroneTaskControl.h>
#include <dji_sdk/SDKControlAuthority.h>
#include <dji_sdk/SetLocalPosRef.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

namespace mavplan::ros1 {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

// Calls a DJI service with a deadline: a node that is not there, or never answers, is a
// refusal with the reason, never a hang.
template <class Srv>
std::pair<bool, std::string> callDji(const std::string& name, Srv& srv, double timeout_s) {
  if (!ros::service::waitForService(name, ros::Duration(timeout_s)))
    return {false, "DJI service " + name + " is not offered"};
  ros::ServiceClient client = ros::NodeHandle().serviceClient<Srv>(name);
  if (!client.call(srv)) return {false, "DJI service " + name + " failed"};
  return {true, ""};
}

template <class Srv>
std::pair<bool, std::string> answer(const std::string& what, const std::string& name, Srv& srv,
                                    double timeout_s) {
  auto [called, why] = callDji(name, srv, timeout_s);
  if (!called) return {false, why};
  const auto& r = srv.response;
  const std::string ack = " (cmd_set " + std::to_string(r.cmd_set) + ", cmd_id " + std::to_string(r.cmd_id) +
                          ", ack_data " + std::to_string(r.ack_data) + ")";
  return {r.result, what + (r.result ? " done" : " refused by the DJI node") + ack};
}

double yawOf(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

}  // namespace

int runDjiBridge(const DjiBridgeOptions& o) {
  ensureRosNode(o.node_name, o.master_timeout_s);
  ros::NodeHandle nh;
  if (o.set_local_pos_ref) {
    dji_sdk::SetLocalPosRef srv;
    const auto [called, why] = callDji("/dji_sdk/set_local_pos_ref", srv, o.service_timeout_s);
    if (!called) throw Error(why + ": is the DJI node running? (--no-local-pos-ref skips this)");
    if (!srv.response.result)
      throw Error(
          "/dji_sdk/set_local_pos_ref refused (no GPS fix?): /dji_sdk/local_position would stay silent");
  }

  std::mutex mutex;  // guards the latest messages below; callbacks run on the spinner's threads
  std::optional<geometry_msgs::QuaternionStamped> attitude, previous_attitude;
  std::optional<geometry_msgs::Vector3Stamped> velocity, rates;
  std::atomic<std::uint64_t> published{0}, skipped_stale{0}, skipped_invalid{0};
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>(o.odom_topic, 10);
  tf2_ros::TransformBroadcaster tf;

  auto attitude_sub = nh.subscribe<geometry_msgs::QuaternionStamped>(
      "/dji_sdk/attitude", 10, [&](const geometry_msgs::QuaternionStamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        previous_attitude = attitude;
        attitude = *m;
      });
  auto velocity_sub = nh.subscribe<geometry_msgs::Vector3Stamped>(
      "/dji_sdk/velocity", 10, [&](const geometry_msgs::Vector3Stamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        velocity = *m;
      });
  auto rates_sub = nh.subscribe<geometry_msgs::Vector3Stamped>(
      "/dji_sdk/angular_velocity_fused", 10, [&](const geometry_msgs::Vector3Stamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        rates = *m;
      });
  auto position_sub = nh.subscribe<geometry_msgs::PointStamped>(
      "/dji_sdk/local_position", 10,
      [&](const geometry_msgs::PointStamped::ConstPtr& p) {
        std::unique_lock<std::mutex> lock(mutex);
        const double t = p->header.stamp.toSec();
        auto fresh = [&](const ros::Time& stamp) { return std::abs(t - stamp.toSec()) <= o.max_skew_s; };
        if (!attitude || !velocity || !fresh(attitude->header.stamp) || !fresh(velocity->header.stamp)) {
          ++skipped_stale;
          return;
        }
        const auto& a = attitude->quaternion;
        Eigen::Quaterniond q(a.w, a.x, a.y, a.z);
        const Eigen::Vector3d v(velocity->vector.x, velocity->vector.y, velocity->vector.z);
        const Eigen::Vector3d position(p->point.x, p->point.y, p->point.z);
        if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 0.1 || !v.allFinite() ||
            !position.allFinite()) {
          ++skipped_invalid;
          return;
        }
        q.normalize();
        double yaw_rate = 0.0;
        if (rates && fresh(rates->header.stamp)) {
          const Eigen::Vector3d w_body(rates->vector.x, rates->vector.y, rates->vector.z);
          yaw_rate = (q * w_body).z();
        } else if (previous_attitude) {
          const auto& b = previous_attitude->quaternion;
          const double dt = attitude->header.stamp.toSec() - previous_attitude->header.stamp.toSec();
          if (dt > 1e-3 && dt < 1.0)
            yaw_rate =
                std::remainder(yawOf(q) - yawOf(Eigen::Quaterniond(b.w, b.x, b.y, b.z)), 2 * M_PI) / dt;
        }
        lock.unlock();
        nav_msgs::Odometry m;
        m.header.stamp = p->header.stamp;
        m.header.frame_id = o.world_frame;
        m.child_frame_id = o.body_frame;
        m.pose.pose.position.x = position.x();
        m.pose.pose.position.y = position.y();
        m.pose.pose.position.z = position.z();
        m.pose.pose.orientation.w = q.w();
        m.pose.pose.orientation.x = q.x();
        m.pose.pose.orientation.y = q.y();
        m.pose.pose.orientation.z = q.z();
        m.twist.twist.linear.x = v.x();  // world frame: RosDrone's dji preset reads it so
        m.twist.twist.linear.y = v.y();
        m.twist.twist.linear.z = v.z();
        m.twist.twist.angular.z = yaw_rate;
        odom_pub.publish(m);
        if (o.tf) {
          geometry_msgs::TransformStamped t;
          t.header = m.header;
          t.child_frame_id = o.body_frame;
          t.transform.translation.x = position.x();
          t.transform.translation.y = position.y();
          t.transform.translation.z = position.z();
          t.transform.rotation = m.pose.pose.orientation;
          tf.sendTransform(t);
        }
        ++published;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  auto trigger = [&](const std::string& name, std::function<std::pair<bool, std::string>()> action) {
    return nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        o.service_prefix + "/" + name,
        [action](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          std::tie(res.success, res.message) = action();
          return true;
        });
  };
  const double timeout = o.service_timeout_s;
  auto authority = [timeout](std::uint8_t enable, const char* what) {
    dji_sdk::SDKControlAuthority srv;
    srv.request.control_enable = enable;
    return answer(what, "/dji_sdk/sdk_control_authority", srv, timeout);
  };
  auto task = [timeout](std::uint8_t task, const char* what) {
    dji_sdk::DroneTaskControl srv;
    srv.request.task = task;
    return answer(what, "/dji_sdk/drone_task_control", srv, timeout);
  };
  using Authority = dji_sdk::SDKControlAuthority::Request;
  using Task = dji_sdk::DroneTaskControl::Request;
  ros::ServiceServer arm =
      trigger("arm", [&] { return authority(Authority::REQUEST_CONTROL, "control authority"); });
  ros::ServiceServer takeoff = trigger("takeoff", [&] { return task(Task::TASK_TAKEOFF, "take-off"); });
  ros::ServiceServer land = trigger("land", [&] { return task(Task::TASK_LAND, "landing"); });
  ros::ServiceServer emergency = trigger(
      "emergency", [&] { return authority(Authority::RELEASE_CONTROL, "control released to the RC"); });

  ros::AsyncSpinner spinner(3);  // a service call in progress never holds odometry up
  spinner.start();
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, onSignal);
  std::cerr << "mavplan_ros dji-bridge: /dji_sdk/* -> " << o.odom_topic << ", services " << o.service_prefix
            << "/{arm,takeoff,land,emergency} (Ctrl-C ends it)\n";
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop && ros::ok()) {
    if (o.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= o.duration_s)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  spinner.stop();
  nlohmann::json j;
  j["odometry_published"] = published.load();
  j["positions_skipped_stale"] = skipped_stale.load();
  j["positions_skipped_invalid"] = skipped_invalid.load();
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace mavplan::ros1
