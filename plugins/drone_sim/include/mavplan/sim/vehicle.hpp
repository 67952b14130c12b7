#pragma once
// Quadrotor kinematics at the level a velocity-commanded autopilot presents: the velocity and
// yaw rate follow their commands through a first-order lag, with the acceleration and yaw rate
// limited. No attitude dynamics (roll and pitch stay zero). Plain value type: no threads.
#include <mavplan/geometry.hpp>

namespace mavplan::sim {

struct VehicleConfig {
  double time_constant_s = 0.25;  // first-order lag of velocity and yaw rate
  double max_accel_mps2 = 3.0;    // limit on |dv/dt| (Euclidean norm)
  double max_speed_mps = 10.0;    // commands are clipped to this norm
  double max_yaw_rate_rps = 1.5;  // commands are clipped to this
};

struct VehicleState {
  Vec3 position = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rps = 0.0;
  Pose pose() const;  // position + yaw as a quaternion
};

class Vehicle {
 public:
  explicit Vehicle(const VehicleConfig& config, const VehicleState& initial = {});

  // Advances by `dt_s` towards the commanded world-frame velocity and yaw rate:
  // the exact step of dv/dt = (v_cmd - v) / tau, then the change clipped to max_accel * dt.
  void step(double dt_s, const Vec3& velocity_cmd_mps, double yaw_rate_cmd_rps);

  const VehicleState& state() const { return state_; }
  void setState(const VehicleState& state) { state_ = state; }
  const VehicleConfig& config() const { return config_; }

 private:
  VehicleConfig config_;
  VehicleState state_;
};

}  // namespace mavplan::sim
