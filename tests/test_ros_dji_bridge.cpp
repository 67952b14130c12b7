// `mavplan_ros dji-bridge` against a stand-in for DJI's Onboard-SDK-ROS 3.8 node (this test:
// its topics and its services, with the service types generated from plugins/drone_ros/dji_sdk
// whose MD5s must equal DJI's), over a roscore of the test's own.
#include "ros_fixture.hpp"
#include "ros_node.hpp"

#include <dji_sdk/DroneTaskControl.h>
#include <dji_sdk/SDKControlAuthority.h>
#include <dji_sdk/SetLocalPosRef.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/QuaternionStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <thread>

namespace {

using mavplan::test::Child;
using mavplan::test::RosMaster;

std::string bridgeLog(const std::string& name) {
  return std::string(MAVPLAN_TEST_DATA_DIR) + "/dji_bridge_" + name + ".log";
}

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}

Child bridge(const std::string& log, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan_ros", "dji-bridge"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return Child(argv, log);
}

// The DJI node as far as the bridge sees it: attitude (yaw 90 degrees), velocity, body rates and
// local position at 50 Hz, and its services, recording the requests in order.
struct FakeDjiNode {
  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> nh;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Publisher attitude, velocity, rates, position;
  ros::ServiceServer pos_ref, authority, task;
  ros::Subscriber odom_sub;
  std::mutex mutex;
  std::vector<std::string> requests;
  std::vector<nav_msgs::Odometry> odometry;
  std::atomic<bool> send_velocity{true}, stop{false};
  std::thread publisher;

  FakeDjiNode() {
    mavplan::ros1::ensureRosNode("fake_dji_sdk", 10.0);
    nh = std::make_unique<ros::NodeHandle>();
    nh->setCallbackQueue(&queue);
    attitude = nh->advertise<geometry_msgs::QuaternionStamped>("/dji_sdk/attitude", 10);
    velocity = nh->advertise<geometry_msgs::Vector3Stamped>("/dji_sdk/velocity", 10);
    rates = nh->advertise<geometry_msgs::Vector3Stamped>("/dji_sdk/angular_velocity_fused", 10);
    position = nh->advertise<geometry_msgs::PointStamped>("/dji_sdk/local_position", 10);
    pos_ref = nh->advertiseService<dji_sdk::SetLocalPosRef::Request, dji_sdk::SetLocalPosRef::Response>(
        "/dji_sdk/set_local_pos_ref", [this](auto&, auto& res) {
          record("set_local_pos_ref");
          res.result = true;
          return true;
        });
    authority =
        nh->advertiseService<dji_sdk::SDKControlAuthority::Request, dji_sdk::SDKControlAuthority::Response>(
            "/dji_sdk/sdk_control_authority", [this](auto& req, auto& res) {
              record("authority " + std::to_string(req.control_enable));
              res.result = true;
              return true;
            });
    task = nh->advertiseService<dji_sdk::DroneTaskControl::Request, dji_sdk::DroneTaskControl::Response>(
        "/dji_sdk/drone_task_control", [this](auto& req, auto& res) {
          record("task " + std::to_string(req.task));
          res.result = req.task != dji_sdk::DroneTaskControl::Request::TASK_LAND;  // a refusal to see
          res.cmd_set = 1;
          res.cmd_id = 42;
          return true;
        });
    odom_sub = nh->subscribe<nav_msgs::Odometry>("/dji_sdk/odometry", 100,
                                                 [this](const nav_msgs::Odometry::ConstPtr& m) {
                                                   std::lock_guard<std::mutex> lock(mutex);
                                                   odometry.push_back(*m);
                                                 });
    spinner = std::make_unique<ros::AsyncSpinner>(2, &queue);
    spinner->start();
    publisher = std::thread([this] {
      while (!stop) {
        const ros::Time now = ros::Time::now();
        geometry_msgs::QuaternionStamped q;
        q.header.stamp = now;
        q.quaternion.z = std::sin(M_PI / 4);
        q.quaternion.w = std::cos(M_PI / 4);
        attitude.publish(q);
        geometry_msgs::Vector3Stamped v;
        v.header.stamp = now;
        v.vector.x = 1.0;
        v.vector.y = 2.0;
        v.vector.z = 0.5;
        if (send_velocity) velocity.publish(v);
        geometry_msgs::Vector3Stamped w;
        w.header.stamp = now;
        w.vector.z = 0.3;
        rates.publish(w);
        geometry_msgs::PointStamped p;
        p.header.stamp = now;
        p.point.x = 3;
        p.point.y = 4;
        p.point.z = 5;
        position.publish(p);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~FakeDjiNode() {
    stop = true;
    publisher.join();
    spinner->stop();
  }
  void record(const std::string& r) {
    std::lock_guard<std::mutex> lock(mutex);
    requests.push_back(r);
  }
  std::size_t odometryCount() {
    std::lock_guard<std::mutex> lock(mutex);
    return odometry.size();
  }
};

std::pair<bool, std::string> callTrigger(const std::string& name) {
  if (!ros::service::waitForService(name, ros::Duration(10.0))) return {false, name + " not offered"};
  std_srvs::Trigger srv;
  if (!ros::service::call(name, srv)) return {false, name + " failed"};
  return {srv.response.success, srv.response.message};
}

TEST(RosDjiBridge, ServiceTypesHaveDjisMd5Sums) {
  // As DJI's generated code for Onboard-SDK-ROS 3.8 records them: a mismatch and the DJI node
  // would refuse every call.
  EXPECT_STREQ(ros::service_traits::md5sum<dji_sdk::SDKControlAuthority>(),
               "ab9a31a36ad499da6a1bb989580360dd");
  EXPECT_STREQ(ros::service_traits::md5sum<dji_sdk::DroneTaskControl>(), "ab91c4042653ca6868c5907bf22e4741");
  EXPECT_STREQ(ros::service_traits::md5sum<dji_sdk::SetLocalPosRef>(), "eb13ac1f1354ccecb7941ee8fa2192e8");
  EXPECT_STREQ(ros::service_traits::datatype<dji_sdk::SDKControlAuthority>(), "dji_sdk/SDKControlAuthority");
}

TEST(RosDjiBridge, FusesDjisTopicsIntoOdometryAndRelaysTheVehicleServices) {
  RosMaster master;
  ASSERT_TRUE(master.waitUp()) << "roscore did not come up";
  FakeDjiNode dji;
  const std::string log = bridgeLog("fuses");
  Child b = bridge(log);
  for (int i = 0; i < 200 && dji.odometryCount() < 20; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(dji.odometryCount(), 20u) << readFile(log);
  {
    std::lock_guard<std::mutex> lock(dji.mutex);
    const nav_msgs::Odometry& m = dji.odometry.back();
    EXPECT_EQ(m.header.frame_id, "world");
    EXPECT_EQ(m.child_frame_id, "base_link");
    EXPECT_DOUBLE_EQ(m.pose.pose.position.x, 3);
    EXPECT_DOUBLE_EQ(m.pose.pose.position.y, 4);
    EXPECT_DOUBLE_EQ(m.pose.pose.position.z, 5);
    EXPECT_NEAR(m.pose.pose.orientation.z, std::sin(M_PI / 4), 1e-9);
    EXPECT_NEAR(m.pose.pose.orientation.w, std::cos(M_PI / 4), 1e-9);
    EXPECT_DOUBLE_EQ(m.twist.twist.linear.x, 1.0);  // ENU, world frame (the dji preset's odom_twist_frame)
    EXPECT_DOUBLE_EQ(m.twist.twist.linear.y, 2.0);
    EXPECT_DOUBLE_EQ(m.twist.twist.linear.z, 0.5);
    EXPECT_NEAR(m.twist.twist.angular.z, 0.3, 1e-9);  // body z rate, level: the world's yaw rate
  }
  // The vehicle's transitions as RosDrone's dji preset calls them.
  const auto arm = callTrigger("/mavplan/dji/arm");
  EXPECT_TRUE(arm.first) << arm.second;
  const auto takeoff = callTrigger("/mavplan/dji/takeoff");
  EXPECT_TRUE(takeoff.first) << takeoff.second;
  const auto land = callTrigger("/mavplan/dji/land");
  EXPECT_FALSE(land.first);
  EXPECT_NE(land.second.find("landing refused by the DJI node (cmd_set 1, cmd_id 42"), std::string::npos)
      << land.second;
  const auto emergency = callTrigger("/mavplan/dji/emergency");
  EXPECT_TRUE(emergency.first) << emergency.second;
  {
    std::lock_guard<std::mutex> lock(dji.mutex);
    EXPECT_EQ(dji.requests, (std::vector<std::string>{"set_local_pos_ref", "authority 1", "task 4", "task 6",
                                                      "authority 0"}));
  }
  // Velocity goes silent: no odometry from stale parts, counted.
  dji.send_velocity = false;
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // max_skew_s 0.1 s passes
  const std::size_t before = dji.odometryCount();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(dji.odometryCount(), before);
  dji.send_velocity = true;
  for (int i = 0; i < 100 && dji.odometryCount() == before; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GT(dji.odometryCount(), before) << "odometry did not resume";
  EXPECT_EQ(b.stop(10.0), 0);
  const std::string out = readFile(log);
  EXPECT_NE(out.find("\"positions_skipped_stale\":"), std::string::npos) << out;
  EXPECT_EQ(out.find("\"positions_skipped_stale\":0"), std::string::npos) << out;
}

TEST(RosDjiBridge, NoDjiNodeIsAClearError) {
  RosMaster master;
  ASSERT_TRUE(master.waitUp()) << "roscore did not come up";
  const std::string log = bridgeLog("no_dji");
  Child b = bridge(log, {"--service-timeout", "0.5"});
  EXPECT_EQ(b.wait(30.0), 2);
  EXPECT_NE(readFile(log).find("/dji_sdk/set_local_pos_ref is not offered"), std::string::npos)
      << readFile(log);
}

}  // namespace
