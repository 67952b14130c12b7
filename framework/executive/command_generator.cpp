#include <mavplan/executive/command_generator.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mavplan::executive {

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

double yawOf(const Pose& pose) {
  const Eigen::Quaterniond& q = pose.orientation;
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

CommandGenerator::CommandGenerator(const ControllerConfig& config) : config_(config) { config_.validate(); }

VelocityCommand CommandGenerator::compute(const CommandInput& input, double dt_s) {
  Vec3 desired = Vec3::Zero();
  if (!input.hold && input.target && input.target->allFinite() && input.position.allFinite()) {
    const Vec3 to = *input.target - input.position;
    const double d = to.norm();
    if (d > 1e-6) {
      double speed = std::min(config_.max_speed_mps, std::max(0.0, input.speed_limit_mps));
      // Brake so the vehicle can stop at the goal: v^2 = 2 a d.
      if (input.final_target) speed = std::min(speed, std::sqrt(2.0 * config_.max_accel_mps2 * d));
      desired = to * (speed / d);
    }
  }
  // Acceleration limit: the change from the previous command is at most a * dt.
  const double dt = std::isfinite(dt_s) && dt_s > 0.0 ? dt_s : 1.0 / config_.command_rate_hz;
  const Vec3 change = desired - last_velocity_;
  const double max_change = config_.max_accel_mps2 * dt;
  Vec3 velocity =
      change.norm() > max_change ? Vec3(last_velocity_ + change * (max_change / change.norm())) : desired;
  if (velocity.norm() > config_.max_speed_mps) velocity *= config_.max_speed_mps / velocity.norm();
  last_velocity_ = velocity;

  VelocityCommand command;
  command.stamp_s = input.stamp_s;
  command.velocity_mps = velocity;
  // Face the direction of travel (of the desired velocity, so the turn starts early).
  const Vec3 heading = desired.head<2>().norm() > config_.min_yaw_speed_mps ? desired : velocity;
  if (heading.head<2>().norm() > config_.min_yaw_speed_mps && std::isfinite(input.yaw_rad)) {
    const double error = wrapAngle(std::atan2(heading.y(), heading.x()) - input.yaw_rad);
    command.yaw_rate_rps =
        std::clamp(config_.yaw_gain_per_s * error, -config_.max_yaw_rate_rps, config_.max_yaw_rate_rps);
  }
  return command;
}

}  // namespace mavplan::executive
