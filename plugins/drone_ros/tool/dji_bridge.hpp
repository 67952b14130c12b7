#pragma once
#include <string>

namespace mavplan::ros1 {

struct DjiBridgeOptions {
  std::string node_name = "mavplan_dji_bridge";
  std::string world_frame = "world";     // frame of the odometry and TF (DJI's local ENU frame)
  std::string body_frame = "base_link";  // the odometry's child frame
  std::string odom_topic = "/dji_sdk/odometry";
  std::string service_prefix = "/mavplan/dji";  // PREFIX/{arm,takeoff,land,emergency}
  bool set_local_pos_ref = true;  // call /dji_sdk/set_local_pos_ref at start (local_position needs it)
  bool tf = true;                 // broadcast world_frame -> body_frame with each odometry
  double max_skew_s = 0.1;        // attitude / velocity this much older than a position: no odometry
  double master_timeout_s = 3.0;
  double service_timeout_s = 5.0;  // a DJI service not offered or answering in this long: refused
  double duration_s = 0.0;         // > 0: end after this many wall seconds
};

// The vehicle-side bridge between DJI Onboard-SDK-ROS 3.8 and RosDrone's `dji` preset: fuses
// /dji_sdk/local_position (ENU), attitude (FLU -> ENU), velocity (ENU) and
// angular_velocity_fused (FLU) into nav_msgs/Odometry (twist in the world frame), and offers
// std_srvs/Trigger services for control authority, take-off, landing and release. Runs until
// SIGINT/SIGTERM (or duration_s); prints its counters as JSON.
int runDjiBridge(const DjiBridgeOptions& options);

}  // namespace mavplan::ros1
