#include <mavplan/sim/vehicle.hpp>

#include <algorithm>
#include <cmath>

namespace mavplan::sim {

Pose VehicleState::pose() const {
  Pose p;
  p.position = position;
  p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()));
  return p;
}

Vehicle::Vehicle(const VehicleConfig& config, const VehicleState& initial)
    : config_(config), state_(initial) {}

void Vehicle::step(double dt_s, const Vec3& velocity_cmd_mps, double yaw_rate_cmd_rps) {
  if (!(dt_s > 0.0)) return;
  Vec3 cmd = velocity_cmd_mps.allFinite() ? velocity_cmd_mps : Vec3::Zero();
  const double speed = cmd.norm();
  if (speed > config_.max_speed_mps) cmd *= config_.max_speed_mps / speed;
  double yaw_cmd = std::isfinite(yaw_rate_cmd_rps) ? yaw_rate_cmd_rps : 0.0;
  yaw_cmd = std::clamp(yaw_cmd, -config_.max_yaw_rate_rps, config_.max_yaw_rate_rps);

  // Exact discretisation of the lag, so the response does not depend on the physics rate.
  const double alpha = config_.time_constant_s > 0.0 ? 1.0 - std::exp(-dt_s / config_.time_constant_s) : 1.0;
  Vec3 dv = alpha * (cmd - state_.velocity_mps);
  const double max_dv = config_.max_accel_mps2 * dt_s;
  if (dv.norm() > max_dv) dv *= max_dv / dv.norm();
  const Vec3 v_old = state_.velocity_mps;
  state_.velocity_mps += dv;
  state_.position += 0.5 * (v_old + state_.velocity_mps) * dt_s;  // trapezoidal: exact for constant accel

  const double yaw_rate_old = state_.yaw_rate_rps;
  state_.yaw_rate_rps += alpha * (yaw_cmd - state_.yaw_rate_rps);
  state_.yaw_rate_rps = std::clamp(state_.yaw_rate_rps, -config_.max_yaw_rate_rps, config_.max_yaw_rate_rps);
  state_.yaw_rad = std::remainder(state_.yaw_rad + 0.5 * (yaw_rate_old + state_.yaw_rate_rps) * dt_s,
                                  2.0 * 3.14159265358979323846);
}

}  // namespace mavplan::sim
