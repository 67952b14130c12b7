#pragma once
// mavplan::SimDrone: the built-in simulator behind DroneInterface. One sim thread steps the
// vehicle (physics_rate_hz), publishes odometry (odometry_rate_hz) and lidar scans
// (lidar_rate_hz) on the simulated clock, and records ground truth. See sim_drone.cpp for the
// locking protocol and plugins/drone_sim/README.md for every parameter.
#include <mavplan/drone.hpp>
#include <mavplan/params.hpp>
#include <mavplan/sim/lidar.hpp>
#include <mavplan/sim/vehicle.hpp>
#include <mavplan/sim/world.hpp>
#include <mavplan/simulation_truth.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mavplan::sim {

// Faults the simulator injects, for the executive's fail-safes (docs/reliability.md). Times
// are simulated seconds after take-off ends; a window's length 0 means to the end of the
// flight; an `_at_s` below 0 (the default) means never.
struct FaultConfig {
  double odometry_dropout_at_s = -1, odometry_dropout_s = 0;  // no odometry published
  double odometry_delay_at_s = -1, odometry_delay_s = 0;      // each message delivered this late
  double odometry_jump_at_s = -1, odometry_jump_m = 0;        // reported position shifted along +y
  double cloud_dropout_at_s = -1, cloud_dropout_s = 0;        // no clouds published
  double cloud_delay_at_s = -1, cloud_delay_s = 0;            // each cloud delivered this late
  double cloud_empty_at_s = -1, cloud_empty_s = 0;            // clouds published without points
  double command_loss_at_s = -1, command_loss_s = 0;          // the vehicle ignores commands
  double lidar_fails_at_s = -1;                               // no clouds from then on
  int cloud_spurious_points = 0;                              // random returns added to every scan
  double cloud_nan_fraction = 0;                              // share of each scan's points made NaN
  bool any() const;
};

struct SimDroneConfig {
  std::uint64_t seed = 0;         // forest (when loaded from params) and all noise
  double real_time_factor = 1.0;  // simulated seconds per wall second
  bool lock_step = false;         // no sim thread: advanceTo() steps it (a replayable flight)
  Vec3 start_position = Vec3::Zero();
  double start_yaw_rad = 0.0;
  double body_radius_m = 0.3;
  double physics_rate_hz = 100.0;
  double command_timeout_s = 0.5;  // no command for this long while flying: brake to hover
  double takeoff_speed_mps = 1.0;
  double land_speed_mps = 0.5;
  double odometry_rate_hz = 15.0;
  double odometry_position_noise_m = 0.0;    // Gaussian std dev per axis
  double odometry_velocity_noise_mps = 0.0;  // Gaussian std dev per axis
  bool lidar_enabled = true;
  double lidar_rate_hz = 10.0;
  LidarConfig lidar;
  Pose lidar_offset;              // sensor pose in the body frame
  double track_interval_s = 0.1;  // moving-obstacle tracks: one point per this much sim time
  VehicleConfig vehicle;
  FaultConfig faults;  // none by default
};

// The declared parameters of the plugin type, and the config they describe. `world_file` is
// loaded by fromParams (relative paths against the working directory; callers holding a
// mission file should resolve it first).
std::vector<ParamSpec> simDroneParamSpecs();
SimDroneConfig simDroneConfigFromParams(const ParamValues& params);

class SimDrone final : public DroneInterface, public SimulationTruth {
 public:
  SimDrone(const SimDroneConfig& config, World world);
  // From plugin params: world_file (empty: ground only) plus the config.
  explicit SimDrone(const ParamValues& params);
  ~SimDrone() override;  // calls stop()

  ClockPtr clock() const override;
  SensingLimits sensingLimits() const override;  // the lidar's range and rate, the vehicle's lag
  GroundTruth groundTruth() const override;
  WorldSketch worldSketch() const override;
  std::vector<Vec3> moverCentersAt(double t_s) const override;  // the scripted motions at t_s
  bool lockStepCapable() const override;  // lock_step set
  void advanceTo(double t_s) override;    // lock-step: simulate up to t_s in the caller's thread
  void start() override;                  // starts the sim thread (once; later calls do nothing)
  void stop() override;                   // joins it; idempotent

  // The vehicle's true state now (no noise), for tests and tools.
  VehicleState trueState() const;
  const World& world() const;
  const SimDroneConfig& config() const;

 protected:
  bool onArm() override;
  bool onDisarm() override;
  bool onTakeOff(double altitude_m) override;  // needs start(); blocks until at altitude
  bool onLand() override;                      // needs start(); blocks until on the ground
  void onEmergencyStop() override;             // brakes to hover, ignores commands from then on
  bool onSendVelocity(const VelocityCommand& command) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavplan::sim

namespace mavplan {
using sim::SimDrone;  // the plugin type's name is "mavplan::SimDrone"
}
