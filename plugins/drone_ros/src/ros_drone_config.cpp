#include "ros_drone_config.hpp"

#include <stdexcept>

namespace mavplan::ros1 {

namespace {

ParamSpec spec(ParamType type, const char* name, const char* def, const char* unit, const char* description,
               std::optional<double> min = std::nullopt, std::optional<double> max = std::nullopt,
               std::vector<std::string> choices = {}) {
  ParamSpec s;
  s.name = name;
  s.type = type;
  s.default_value = def;
  s.unit = unit;
  s.description = description;
  s.min = min;
  s.max = max;
  s.choices = std::move(choices);
  return s;
}
ParamSpec text(const char* name, const char* def, const char* description,
               std::vector<std::string> choices = {}) {
  return spec(ParamType::String, name, def, "", description, std::nullopt, std::nullopt, std::move(choices));
}
ParamSpec num(const char* name, const char* def, const char* unit, const char* description, double min,
              double max) {
  return spec(ParamType::Double, name, def, unit, description, min, max);
}

// What each preset fills in (docs/ros.md has the table, with the sources).
struct Preset {
  const char* cloud;
  const char* odom;
  const char* command;
  const char* command_type;
  const char* world_frame;
  bool twist_in_body;
  const char *arm, *takeoff, *land, *emergency;
};

const Preset& presetNamed(const std::string& name) {
  // plain: the names `mavplan_ros sim-node` serves.
  static const Preset plain{
      "/mavplan/points", "/mavplan/odom",    "/mavplan/cmd_vel", "twist_stamped",     "world", true,
      "/mavplan/arm",    "/mavplan/takeoff", "/mavplan/land",    "/mavplan/emergency"};
  // MAVROS with PX4: the vehicle side (a bridge, or the pilot) arms and switches to OFFBOARD.
  static const Preset mavros{"/velodyne_points",
                             "/mavros/local_position/odom",
                             "/mavros/setpoint_velocity/cmd_vel",
                             "twist_stamped",
                             "map",
                             true,
                             "",
                             "",
                             "",
                             ""};
  // DJI Onboard-SDK-ROS 3.x, as the paper's M600 flew, through `mavplan_ros dji-bridge`: it
  // fuses /dji_sdk/local_position, attitude and velocity into /dji_sdk/odometry and offers
  // control authority, take-off, landing and release as Trigger services.
  static const Preset dji{"/velodyne_points",
                          "/dji_sdk/odometry",
                          "/dji_sdk/flight_control_setpoint_generic",
                          "dji_joy",
                          "world",
                          false,
                          "/mavplan/dji/arm",
                          "/mavplan/dji/takeoff",
                          "/mavplan/dji/land",
                          "/mavplan/dji/emergency"};
  if (name == "mavros") return mavros;
  if (name == "dji") return dji;
  return plain;
}

std::string orDefault(const std::string& value, const char* preset_value) {
  return value.empty() ? std::string(preset_value) : value;
}

}  // namespace

std::vector<ParamSpec> rosDroneParamSpecs() {
  return {
      text("preset", "plain",
           "topic names, message types and frames: plain (mavplan_ros sim-node), mavros, dji",
           {"plain", "mavros", "dji"}),
      text("node_name", "mavplan", "the ROS node's name"),
      text("cloud_topic", "", "sensor_msgs/PointCloud2 in (empty: the preset's)"),
      text("odom_topic", "", "nav_msgs/Odometry in (empty: the preset's)"),
      text("command_topic", "", "velocity + yaw-rate command out (empty: the preset's)"),
      text("command_type", "", "twist_stamped, twist or dji_joy (empty: the preset's)",
           {"", "twist_stamped", "twist", "dji_joy"}),
      text("world_frame", "", "the frame odometry, commands and the map are in (empty: the preset's)"),
      text("odom_twist_frame", "", "body (nav_msgs: child_frame_id) or world (empty: the preset's)",
           {"", "body", "world"}),
      text("sensor_pose", "tf",
           "the cloud's pose: tf (world_frame <- the cloud's frame at its stamp) or mount "
           "(the odometry pose nearest the stamp composed with mount_*)",
           {"tf", "mount"}),
      num("mount_x_m", "0", "m", "sensor position in the body frame (sensor_pose: mount)", -10, 10),
      num("mount_y_m", "0", "m", "", -10, 10),
      num("mount_z_m", "0", "m", "", -10, 10),
      num("mount_roll_deg", "0", "deg", "sensor orientation in the body frame", -180, 180),
      num("mount_pitch_deg", "0", "deg", "", -180, 180),
      num("mount_yaw_deg", "0", "deg", "", -180, 180),
      num("tf_timeout_s", "0.1", "s", "wait for the transform at a cloud's stamp; then the cloud is dropped",
          0, 5),
      num("command_rate_hz", "15", "Hz", "command publication rate (PX4 OFFBOARD needs > 2 Hz)", 2, 200),
      num("command_timeout_s", "0.5", "s", "an executive command older than this is replaced by hover (zero)",
          0.01, 10),
      num("command_thread_priority", "20", "",
          "SCHED_FIFO priority of the command stream's thread (0: normal scheduling; without the privilege: "
          "normal, with a warning)",
          0, 99),
      text("arm_service", "",
           "std_srvs/Trigger called by arm() (empty: the preset's; none: arming is the "
           "vehicle side's)"),
      text("takeoff_service", "",
           "std_srvs/Trigger called by takeOff() (none: climb with velocity commands)"),
      text("land_service", "", "std_srvs/Trigger called by land() (none: descend with velocity commands)"),
      text("emergency_service", "", "std_srvs/Trigger called by emergencyStop() (none: command hover)"),
      num("service_timeout_s", "5", "s", "a service that does not answer within this is a refusal", 0.1, 120),
      num("takeoff_speed_mps", "1", "m/s", "climb speed to the take-off altitude", 0.05, 5),
      num("land_speed_mps", "0.5", "m/s", "descent speed when landing without a service", 0.05, 3),
      num("altitude_tolerance_m", "0.2", "m", "take-off done within this of the altitude", 0.01, 5),
      num("takeoff_timeout_s", "60", "s", "take-off or landing not done in this long: refused", 1, 600),
      num("master_timeout_s", "3", "s", "how long to look for the ROS master (ROS_MASTER_URI) at start-up",
          0.1, 60),
      text("viz_prefix", "/mavplan/viz",
           "namespace of the visualisation topics (paths, map, movers, state; config/rviz/mavplan.rviz); "
           "empty: none"),
      num("viz_rate_hz", "2", "Hz", "how often the visualisation topics are refreshed", 0.1, 20),
      num("sensor_range_m", "100", "m", "the lidar's range, for the executive's speed cap (VLP-16: 100 m)",
          0.1, 1000),
      num("scan_rate_hz", "10", "Hz", "clouds per second, for the speed cap (VLP-16: 10 Hz)", 0.1, 100),
      num("response_lag_s", "0.3", "s", "how far the vehicle's velocity lags its command, for the speed cap",
          0, 5),
      num("max_decel_mps2", "2", "m/s^2", "the vehicle's braking, for the speed cap", 0.1, 20),
  };
}

RosDroneConfig readRosDroneConfig(const ParamValues& p) {
  RosDroneConfig c;
  c.preset = p.getString("preset");
  const Preset& preset = presetNamed(c.preset);
  c.node_name = p.getString("node_name");
  c.cloud_topic = orDefault(p.getString("cloud_topic"), preset.cloud);
  c.odom_topic = orDefault(p.getString("odom_topic"), preset.odom);
  c.command_topic = orDefault(p.getString("command_topic"), preset.command);
  const std::string type = orDefault(p.getString("command_type"), preset.command_type);
  c.command_type = type == "twist"     ? CommandType::Twist
                   : type == "dji_joy" ? CommandType::DjiJoy
                                       : CommandType::TwistStamped;
  c.world_frame = orDefault(p.getString("world_frame"), preset.world_frame);
  const std::string twist = p.getString("odom_twist_frame");
  c.odom_twist_in_body = twist.empty() ? preset.twist_in_body : twist == "body";
  c.sensor_pose_from_tf = p.getString("sensor_pose") == "tf";
  c.mount_x_m = p.getDouble("mount_x_m");
  c.mount_y_m = p.getDouble("mount_y_m");
  c.mount_z_m = p.getDouble("mount_z_m");
  c.mount_roll_deg = p.getDouble("mount_roll_deg");
  c.mount_pitch_deg = p.getDouble("mount_pitch_deg");
  c.mount_yaw_deg = p.getDouble("mount_yaw_deg");
  c.tf_timeout_s = p.getDouble("tf_timeout_s");
  c.command_rate_hz = p.getDouble("command_rate_hz");
  c.command_timeout_s = p.getDouble("command_timeout_s");
  c.command_thread_priority = static_cast<int>(p.getDouble("command_thread_priority"));
  c.arm_service = orDefault(p.getString("arm_service"), preset.arm);
  c.takeoff_service = orDefault(p.getString("takeoff_service"), preset.takeoff);
  c.land_service = orDefault(p.getString("land_service"), preset.land);
  c.emergency_service = orDefault(p.getString("emergency_service"), preset.emergency);
  c.service_timeout_s = p.getDouble("service_timeout_s");
  c.takeoff_speed_mps = p.getDouble("takeoff_speed_mps");
  c.land_speed_mps = p.getDouble("land_speed_mps");
  c.altitude_tolerance_m = p.getDouble("altitude_tolerance_m");
  c.takeoff_timeout_s = p.getDouble("takeoff_timeout_s");
  c.master_timeout_s = p.getDouble("master_timeout_s");
  c.viz_prefix = p.getString("viz_prefix");
  c.viz_rate_hz = p.getDouble("viz_rate_hz");
  c.sensor_range_m = p.getDouble("sensor_range_m");
  c.scan_rate_hz = p.getDouble("scan_rate_hz");
  c.response_lag_s = p.getDouble("response_lag_s");
  c.max_decel_mps2 = p.getDouble("max_decel_mps2");
  for (const auto& [name, value] : {std::pair{"cloud_topic", &c.cloud_topic},
                                    {"odom_topic", &c.odom_topic},
                                    {"command_topic", &c.command_topic},
                                    {"world_frame", &c.world_frame}})
    if (value->empty()) throw std::invalid_argument(std::string("RosDrone: ") + name + " is empty");
  return c;
}

}  // namespace mavplan::ros1
