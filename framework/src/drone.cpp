// The platform state machine of DroneInterface.
//
// Locking protocol
// ----------------
// `state_mutex_` guards `state_` and `transition_in_progress_` and is only ever held for a few
// instructions: never while a backend hook runs, so a hook may call state(), publishCloud() or
// publishOdometry(), and another thread may call emergencyStop(), without deadlock.
//
// A transition (arm, disarm, takeOff, land) runs in three steps:
//   1. claim:   under the mutex, refuse (return false) unless the state is `from` and no other
//               transition is in progress; otherwise mark one in progress and enter `via`
//               (TakingOff / Landing; arm and disarm have no intermediate state, so `via` is
//               `from` there);
//   2. hook:    run the backend hook without the mutex;
//   3. finish:  under the mutex, clear the in-progress mark and enter `to` if the hook
//               succeeded, `from` if it failed or threw (the exception is rethrown).
// So two transitions never interleave: a second one started while the first runs is refused,
// it does not wait (a hook that calls a transition itself gets false instead of a deadlock).
//
// emergencyStop() is deliberately outside this protocol: it enters Emergency at once, whatever
// is in progress, and then calls onEmergencyStop(), possibly while another hook still runs on
// another thread (the backend must let the emergency win). A transition whose hook returns
// after an emergency leaves the state Emergency and returns false. Emergency is final: no
// transition leaves it; the backend has to be recreated.
//
// sendVelocity() checks for Flying under the mutex and then calls onSendVelocity() without
// it, like the other hooks. It does not claim the state machine (so a stream of commands never
// makes land() fail), hence a command checked just before land() or emergencyStop() began may
// still reach the backend while onLand() / onEmergencyStop() runs; backends must ignore
// velocity commands once landing or stopping has started.
#include <mavplan/drone.hpp>
#include <mavplan/simulation_truth.hpp>

namespace mavplan {

ClockPtr DroneInterface::clock() const {
  static const ClockPtr wall_clock = std::make_shared<ScaledClock>(1.0);
  return wall_clock;
}

const char* toString(PlatformState state) {
  switch (state) {
    case PlatformState::Disarmed:
      return "disarmed";
    case PlatformState::Landed:
      return "landed";
    case PlatformState::TakingOff:
      return "taking_off";
    case PlatformState::Flying:
      return "flying";
    case PlatformState::Landing:
      return "landing";
    case PlatformState::Emergency:
      return "emergency";
  }
  return "unknown";
}

bool DroneInterface::transition(PlatformState from, PlatformState via, PlatformState to,
                                const std::function<bool()>& hook) {
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (transition_in_progress_ || state_ != from) return false;
    transition_in_progress_ = true;
    state_ = via;
  }
  // Ends the transition; leaves an emergency that happened meanwhile in place.
  auto finish = [&](bool ok) {
    std::lock_guard<std::mutex> lock(state_mutex_);
    transition_in_progress_ = false;
    if (state_ == PlatformState::Emergency) return false;
    state_ = ok ? to : from;
    return ok;
  };
  bool ok = false;
  try {
    ok = hook();
  } catch (...) {
    finish(false);
    throw;
  }
  return finish(ok);
}

bool DroneInterface::arm() {
  return transition(PlatformState::Disarmed, PlatformState::Disarmed, PlatformState::Landed,
                    [this] { return onArm(); });
}

bool DroneInterface::disarm() {
  return transition(PlatformState::Landed, PlatformState::Landed, PlatformState::Disarmed,
                    [this] { return onDisarm(); });
}

bool DroneInterface::takeOff(double altitude_m) {
  return transition(PlatformState::Landed, PlatformState::TakingOff, PlatformState::Flying,
                    [this, altitude_m] { return onTakeOff(altitude_m); });
}

bool DroneInterface::land() {
  return transition(PlatformState::Flying, PlatformState::Landing, PlatformState::Landed,
                    [this] { return onLand(); });
}

void DroneInterface::emergencyStop() {
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    state_ = PlatformState::Emergency;
  }
  onEmergencyStop();
}

bool DroneInterface::sendVelocity(const VelocityCommand& command) {
  {
    std::lock_guard<std::mutex> lock(state_mutex_);
    if (state_ != PlatformState::Flying) return false;
  }
  return onSendVelocity(command);
}

PlatformState DroneInterface::state() const {
  std::lock_guard<std::mutex> lock(state_mutex_);
  return state_;
}

void DroneInterface::publishCloud(const PointCloud& sensor_frame, const Pose& sensor_pose) const {
  if (cloud_callback_) cloud_callback_(sensor_frame, sensor_pose);
}

void DroneInterface::publishOdometry(const Odometry& odometry) const {
  if (odometry_callback_) odometry_callback_(odometry);
}

// Out of line: the vtable and type_info live in the framework, so a plugin's SimDrone and the
// mission runner's dynamic_cast agree on one type.
SimulationTruth::~SimulationTruth() = default;
std::vector<Vec3> SimulationTruth::moverCentersAt(double) const { return {}; }

}  // namespace mavplan
