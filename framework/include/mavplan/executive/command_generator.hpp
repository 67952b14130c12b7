#pragma once
// Command generation (pure logic): velocity toward P_next limited in speed and acceleration,
// and a yaw rate that turns the vehicle to face its direction of travel (the authors' code
// always sent 0). The command thread calls compute() at command_rate_hz.
#include <mavplan/drone.hpp>

#include <optional>

namespace mavplan::executive {

struct ControllerConfig {
  double max_speed_mps = 2.0;
  double max_accel_mps2 = 2.0;
  // Turns: the speed at a point of curvature k is at most sqrt(max_lateral_accel_mps2 / k), and
  // the braking for it starts turn_lead_s earlier than the braking distance alone says (the
  // command's ramp and the vehicle's response lag behind the limit). See docs/tracking.md.
  double max_lateral_accel_mps2 = 1.0;
  double turn_lead_s = 0.5;
  double max_yaw_rate_rps = 1.0;
  double yaw_gain_per_s = 1.5;     // yaw rate = gain * heading error, then limited
  double min_yaw_speed_mps = 0.2;  // below this horizontal speed the heading is held
  double command_rate_hz = 15.0;   // the paper's rate
  void validate() const;           // std::invalid_argument naming the bad field
};

struct CommandInput {
  Vec3 position = Vec3::Zero();
  double yaw_rad = 0.0;
  std::optional<Vec3> target;      // P_next; none = hold position (zero velocity)
  bool hold = false;               // zero velocity (replan in flight, hover, stop)
  bool final_target = false;       // the target is the goal: brake to arrive there
  double speed_limit_mps = 1e300;  // from the path ahead (TrajectoryEstimator::speedLimit)
  double stamp_s = 0.0;
};

class CommandGenerator {
 public:
  explicit CommandGenerator(const ControllerConfig& config);
  const ControllerConfig& config() const { return config_; }
  // The next command; `dt_s` is the time since the previous one (the accel limit uses it).
  VelocityCommand compute(const CommandInput& input, double dt_s);
  // Forget the previous velocity (e.g. after take-off, when the vehicle is at rest).
  void reset(const Vec3& velocity_mps = Vec3::Zero()) { last_velocity_ = velocity_mps; }

 private:
  ControllerConfig config_;
  Vec3 last_velocity_ = Vec3::Zero();
};

// Wraps an angle to (-pi, pi].
double wrapAngle(double a);
// Yaw (rotation about z) of an orientation.
double yawOf(const Pose& pose);

}  // namespace mavplan::executive
