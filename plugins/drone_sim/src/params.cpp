// The SimDrone's declared parameters (the plugin's ParamSpecs) and their mapping to the config.
// plugins/drone_sim/README.md documents the same list; keep both in step.
#include <mavplan/errors.hpp>
#include <mavplan/sim/sim_drone.hpp>

#include <cmath>

namespace mavplan::sim {

namespace {
ParamSpec num(const char* name, const char* def, const char* unit, const char* description,
              std::optional<double> min = std::nullopt, std::optional<double> max = std::nullopt) {
  ParamSpec s;
  s.name = name;
  s.type = ParamType::Double;
  s.default_value = def;
  s.unit = unit;
  s.description = description;
  s.min = min;
  s.max = max;
  return s;
}
ParamSpec typed(ParamType type, const char* name, const char* def, const char* unit, const char* description,
                std::optional<double> min = std::nullopt, std::optional<double> max = std::nullopt) {
  ParamSpec s = num(name, def, unit, description, min, max);
  s.type = type;
  return s;
}
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}  // namespace

std::vector<ParamSpec> simDroneParamSpecs() {
  return {
      typed(ParamType::String, "world_file", "", "",
            "world YAML (ground, obstacles, forests, moving obstacles); empty: ground plane only"),
      typed(ParamType::Int, "seed", "0", "", "seeds the forest generator, lidar and odometry noise", 0.0),
      num("real_time_factor", "1", "", "simulated seconds per wall second (mavplan fly --speed)", 0.01,
          1000.0),
      num("start_x_m", "0", "m", "start position x (the vehicle starts landed here)", -1e5, 1e5),
      num("start_y_m", "0", "m", "start position y", -1e5, 1e5),
      num("start_z_m", "0", "m", "start position z: the ground height the vehicle rests and lands at", -1e4,
          1e4),
      num("start_yaw_deg", "0", "deg", "start heading, from +x counter-clockwise", -3600.0, 3600.0),
      num("body_radius_m", "0.3", "m", "ground-truth collision sphere of the vehicle", 0.01, 10.0),
      num("physics_rate_hz", "100", "Hz", "vehicle integration rate (simulated time)", 10.0, 5000.0),
      num("velocity_time_constant_s", "0.25", "s", "first-order lag of velocity and yaw rate", 0.0, 10.0),
      num("max_accel_mps2", "3", "m/s^2", "limit on the vehicle's acceleration (norm)", 0.01, 100.0),
      num("max_speed_mps", "10", "m/s", "velocity commands are clipped to this norm", 0.01, 100.0),
      num("max_yaw_rate_rps", "1.5", "rad/s", "yaw-rate commands are clipped to this", 0.01, 20.0),
      num("command_timeout_s", "0.5", "s", "no velocity command for this long while flying: brake to hover",
          0.01, 60.0),
      num("takeoff_speed_mps", "1", "m/s", "climb speed of take-off", 0.01, 20.0),
      num("land_speed_mps", "0.5", "m/s", "descent speed of landing", 0.01, 20.0),
      num("odometry_rate_hz", "15", "Hz", "odometry publication rate (simulated time)", 0.1, 1000.0),
      num("odometry_position_noise_m", "0", "m", "Gaussian noise (std dev per axis) on published positions",
          0.0, 10.0),
      num("odometry_velocity_noise_mps", "0", "m/s",
          "Gaussian noise (std dev per axis) on published velocities", 0.0, 10.0),
      typed(ParamType::Bool, "lidar_enabled", "true", "", "simulate and publish lidar scans"),
      typed(
          ParamType::Bool, "lock_step", "false", "",
          "no sim thread: the executive steps the simulation (executive.lock_step, mavplan fly --lock-step)"),
      num("lidar_rate_hz", "10", "Hz", "scans per simulated second", 0.1, 100.0),
      typed(ParamType::Int, "lidar_rings", "16", "", "number of rings (VLP-16: 16)", 1.0, 128.0),
      num("lidar_min_elevation_deg", "-15", "deg", "elevation of ring 0", -90.0, 90.0),
      num("lidar_max_elevation_deg", "15", "deg", "elevation of the top ring", -90.0, 90.0),
      num("lidar_azimuth_resolution_deg", "0.2", "deg", "horizontal step (0.2: 1800 columns, 28,800 rays)",
          0.01, 360.0),
      num("lidar_min_range_m", "0.3", "m", "returns closer than this are dropped", 0.0, 100.0),
      num("lidar_max_range_m", "30", "m", "no returns beyond this", 0.1, 500.0),
      num("lidar_range_noise_m", "0.02", "m", "Gaussian range noise (std dev) along each ray", 0.0, 5.0),
      num("lidar_offset_x_m", "0", "m", "sensor position in the body frame (x forward)", -10.0, 10.0),
      num("lidar_offset_y_m", "0", "m", "sensor position in the body frame (y left)", -10.0, 10.0),
      num("lidar_offset_z_m", "0.1", "m", "sensor position in the body frame (z up)", -10.0, 10.0),
      num("lidar_pitch_deg", "0", "deg", "sensor pitch in the body frame (positive: nose down)", -90.0, 90.0),
      num("track_interval_s", "0.1", "s", "moving-obstacle tracks in worldSketch(): one point per interval",
          0.001, 60.0),
      // Fault injection (off by default; docs/reliability.md). Times: simulated seconds after
      // take-off; a window's length 0: to the end of the flight; a start below 0: never.
      num("fault_odometry_dropout_at_s", "-1", "s", "no odometry published from then", -1.0, 1e6),
      num("fault_odometry_dropout_s", "0", "s", "for this long (0: for good)", 0.0, 1e6),
      num("fault_odometry_delay_at_s", "-1", "s", "odometry delivered late from then on", -1.0, 1e6),
      num("fault_odometry_delay_s", "0", "s", "by this much", 0.0, 60.0),
      num("fault_odometry_jump_at_s", "-1", "s", "reported position jumps from then on", -1.0, 1e6),
      num("fault_odometry_jump_m", "0", "m", "by this much along +y (the scans' sensor pose too)", -1e3, 1e3),
      num("fault_cloud_dropout_at_s", "-1", "s", "no clouds published from then", -1.0, 1e6),
      num("fault_cloud_dropout_s", "0", "s", "for this long (0: for good)", 0.0, 1e6),
      num("fault_cloud_delay_at_s", "-1", "s", "clouds delivered late from then on", -1.0, 1e6),
      num("fault_cloud_delay_s", "0", "s", "by this much", 0.0, 60.0),
      num("fault_cloud_empty_at_s", "-1", "s", "clouds published without points from then", -1.0, 1e6),
      num("fault_cloud_empty_s", "0", "s", "for this long (0: for good)", 0.0, 1e6),
      num("fault_command_loss_at_s", "-1", "s", "the vehicle ignores commands from then", -1.0, 1e6),
      num("fault_command_loss_s", "0", "s", "for this long (0: for good)", 0.0, 1e6),
      num("fault_lidar_fails_at_s", "-1", "s", "the lidar stops for good", -1.0, 1e6),
      typed(ParamType::Int, "fault_cloud_spurious_points", "0", "",
            "random returns within 10 m added to every scan", 0.0, 1e6),
      num("fault_cloud_nan_fraction", "0", "", "share of every scan's points replaced by NaN", 0.0, 1.0),
  };
}

SimDroneConfig simDroneConfigFromParams(const ParamValues& p) {
  SimDroneConfig c;
  c.seed = std::uint64_t(p.getInt("seed"));
  c.real_time_factor = p.getDouble("real_time_factor");
  c.start_position = Vec3(p.getDouble("start_x_m"), p.getDouble("start_y_m"), p.getDouble("start_z_m"));
  c.start_yaw_rad = p.getDouble("start_yaw_deg") * kDeg;
  c.body_radius_m = p.getDouble("body_radius_m");
  c.physics_rate_hz = p.getDouble("physics_rate_hz");
  c.vehicle.time_constant_s = p.getDouble("velocity_time_constant_s");
  c.vehicle.max_accel_mps2 = p.getDouble("max_accel_mps2");
  c.vehicle.max_speed_mps = p.getDouble("max_speed_mps");
  c.vehicle.max_yaw_rate_rps = p.getDouble("max_yaw_rate_rps");
  c.command_timeout_s = p.getDouble("command_timeout_s");
  c.takeoff_speed_mps = p.getDouble("takeoff_speed_mps");
  c.land_speed_mps = p.getDouble("land_speed_mps");
  c.odometry_rate_hz = p.getDouble("odometry_rate_hz");
  c.odometry_position_noise_m = p.getDouble("odometry_position_noise_m");
  c.odometry_velocity_noise_mps = p.getDouble("odometry_velocity_noise_mps");
  c.lidar_enabled = p.getBool("lidar_enabled");
  c.lock_step = p.getBool("lock_step");
  c.lidar_rate_hz = p.getDouble("lidar_rate_hz");
  c.lidar.rings = int(p.getInt("lidar_rings"));
  c.lidar.min_elevation_deg = p.getDouble("lidar_min_elevation_deg");
  c.lidar.max_elevation_deg = p.getDouble("lidar_max_elevation_deg");
  c.lidar.azimuth_resolution_deg = p.getDouble("lidar_azimuth_resolution_deg");
  c.lidar.min_range_m = p.getDouble("lidar_min_range_m");
  c.lidar.max_range_m = p.getDouble("lidar_max_range_m");
  c.lidar.range_noise_m = p.getDouble("lidar_range_noise_m");
  c.lidar_offset.position =
      Vec3(p.getDouble("lidar_offset_x_m"), p.getDouble("lidar_offset_y_m"), p.getDouble("lidar_offset_z_m"));
  // Positive pitch tilts the sensor's x axis down (rotation about +y by +pitch).
  c.lidar_offset.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(p.getDouble("lidar_pitch_deg") * kDeg, Vec3::UnitY()));
  c.track_interval_s = p.getDouble("track_interval_s");
  FaultConfig& f = c.faults;
  f.odometry_dropout_at_s = p.getDouble("fault_odometry_dropout_at_s");
  f.odometry_dropout_s = p.getDouble("fault_odometry_dropout_s");
  f.odometry_delay_at_s = p.getDouble("fault_odometry_delay_at_s");
  f.odometry_delay_s = p.getDouble("fault_odometry_delay_s");
  f.odometry_jump_at_s = p.getDouble("fault_odometry_jump_at_s");
  f.odometry_jump_m = p.getDouble("fault_odometry_jump_m");
  f.cloud_dropout_at_s = p.getDouble("fault_cloud_dropout_at_s");
  f.cloud_dropout_s = p.getDouble("fault_cloud_dropout_s");
  f.cloud_delay_at_s = p.getDouble("fault_cloud_delay_at_s");
  f.cloud_delay_s = p.getDouble("fault_cloud_delay_s");
  f.cloud_empty_at_s = p.getDouble("fault_cloud_empty_at_s");
  f.cloud_empty_s = p.getDouble("fault_cloud_empty_s");
  f.command_loss_at_s = p.getDouble("fault_command_loss_at_s");
  f.command_loss_s = p.getDouble("fault_command_loss_s");
  f.lidar_fails_at_s = p.getDouble("fault_lidar_fails_at_s");
  f.cloud_spurious_points = int(p.getInt("fault_cloud_spurious_points"));
  f.cloud_nan_fraction = p.getDouble("fault_cloud_nan_fraction");
  // Rules between keys, named by key (each key's own range is checked by its spec).
  if (!(c.lidar.min_range_m < c.lidar.max_range_m))
    throw ConfigError("lidar_min_range_m (" + std::to_string(c.lidar.min_range_m) +
                      ") must be below lidar_max_range_m (" + std::to_string(c.lidar.max_range_m) + ")");
  if (!(c.lidar.min_elevation_deg <= c.lidar.max_elevation_deg))
    throw ConfigError("lidar_min_elevation_deg must not exceed lidar_max_elevation_deg");
  return c;
}

}  // namespace mavplan::sim
