#pragma once
// RosDrone's parameters (plugins/drone_ros/README.md documents the same list; keep both in
// step) and the presets that fill in topic names, message types and frames.
#include <mavplan/params.hpp>

#include <string>
#include <vector>

namespace mavplan::ros1 {

enum class CommandType { TwistStamped, Twist, DjiJoy };

struct RosDroneConfig {
  std::string preset = "plain";
  std::string node_name = "mavplan";
  std::string cloud_topic, odom_topic, command_topic;
  CommandType command_type = CommandType::TwistStamped;
  std::string world_frame;
  bool odom_twist_in_body = true;   // nav_msgs' convention: the twist is in child_frame_id
  bool sensor_pose_from_tf = true;  // else: the odometry pose composed with the mount below
  double mount_x_m = 0, mount_y_m = 0, mount_z_m = 0, mount_roll_deg = 0, mount_pitch_deg = 0,
         mount_yaw_deg = 0;
  double tf_timeout_s = 0.1;
  double command_rate_hz = 15.0;
  double command_timeout_s = 0.5;
  int command_thread_priority = 20;  // SCHED_FIFO; 0: normal scheduling
  std::string arm_service, takeoff_service, land_service, emergency_service;
  double service_timeout_s = 5.0;
  double takeoff_speed_mps = 1.0, land_speed_mps = 0.5;
  double altitude_tolerance_m = 0.2;
  double takeoff_timeout_s = 60.0;
  double master_timeout_s = 3.0;
  std::string viz_prefix = "/mavplan/viz";  // empty: no visualisation topics
  double viz_rate_hz = 2.0;
  // What the executive's speed cap needs (speed_cap.hpp); a VLP-16 on a multirotor by default.
  double sensor_range_m = 100.0, scan_rate_hz = 10.0, response_lag_s = 0.3, max_decel_mps2 = 2.0;
};

std::vector<ParamSpec> rosDroneParamSpecs();
// The validated params with the preset's defaults for every name left empty. Throws
// std::invalid_argument naming the parameter on an inconsistent combination.
RosDroneConfig readRosDroneConfig(const ParamValues& params);

}  // namespace mavplan::ros1
