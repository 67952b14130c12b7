#pragma once
// Plugin kind "drone": the vehicle. Modelled on aerostack2's platform: public non-virtual
// methods enforce the platform state machine, and implementations fill in protected hooks,
// so no backend can accept a velocity command while landed or skip the emergency state.
#include <mavplan/clock.hpp>
#include <mavplan/geometry.hpp>
#include <mavplan/map.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace mavplan {

enum class PlatformState { Disarmed, Landed, TakingOff, Flying, Landing, Emergency };
const char* toString(PlatformState state);

struct Odometry {
  double stamp_s = 0.0;
  Pose pose;
  Vec3 velocity_mps = Vec3::Zero();  // world frame
  double yaw_rate_rps = 0.0;
};

// Velocity in the world frame plus yaw rate: the paper's control output.
struct VelocityCommand {
  double stamp_s = 0.0;
  Vec3 velocity_mps = Vec3::Zero();
  double yaw_rate_rps = 0.0;
};

// What the vehicle can see and how fast it can stop: the executive caps its speed by these
// (docs/reliability.md). Unknown fields stay NaN and the executive assumes the config's worst case.
struct SensingLimits {
  double range_m = std::numeric_limits<double>::quiet_NaN();         // farthest obstacle seen
  double scan_rate_hz = std::numeric_limits<double>::quiet_NaN();    // new clouds per second
  double response_lag_s = std::numeric_limits<double>::quiet_NaN();  // velocity behind its command
  double max_decel_mps2 = std::numeric_limits<double>::quiet_NaN();  // the vehicle's braking limit
};

// What a backend received and dropped, by name (e.g. "clouds_dropped_malformed"): the flight
// summary reports them.
using DroneCounters = std::map<std::string, std::uint64_t>;

class DroneInterface {
 public:
  using CloudCallback = std::function<void(const PointCloud& sensor_frame, const Pose& sensor_pose)>;
  using OdometryCallback = std::function<void(const Odometry&)>;

  virtual ~DroneInterface() = default;

  // State transitions. Each returns false, leaving the state unchanged, when the transition
  // is not allowed from the current state or the backend refuses it.
  bool arm();                       // Disarmed -> Landed
  bool disarm();                    // Landed -> Disarmed
  bool takeOff(double altitude_m);  // Landed -> TakingOff -> Flying
  bool land();                      // Flying -> Landing -> Landed
  void emergencyStop();             // any -> Emergency; the backend must stop the motors or hover

  // Accepted only while Flying; otherwise refused (returns false) and the backend is not called.
  bool sendVelocity(const VelocityCommand& command);

  PlatformState state() const;

  // The clock odometry and cloud stamps are on. Default: the wall clock.
  virtual ClockPtr clock() const;
  // The sensor's range and rate and the vehicle's braking, as far as the backend knows them.
  virtual SensingLimits sensingLimits() const { return {}; }
  // Inputs received and dropped so far; safe from any thread.
  virtual DroneCounters counters() const { return {}; }

  // Starts / stops streaming odometry and clouds to the callbacks (backend threads). start()
  // is called after the callbacks are set and before arm(); stop() is idempotent and joins the
  // backend's threads, after which no callback runs. Defaults do nothing.
  virtual void start() {}
  virtual void stop() {}

  // Lock-step flights (ExecutiveConfig::lock_step): a backend that simulates its vehicle may
  // run without a thread of its own, advancing its simulation (and clock()) to t_s in the
  // caller's thread and invoking the callbacks there, so a seed replays byte for byte. Returns
  // false when the backend cannot (every real vehicle: its time is the world's).
  virtual bool lockStepCapable() const { return false; }
  virtual void advanceTo(double /*t_s*/) {}

  // Callbacks are set before start() and invoked from the backend's threads.
  void setCloudCallback(CloudCallback callback) { cloud_callback_ = std::move(callback); }
  void setOdometryCallback(OdometryCallback callback) { odometry_callback_ = std::move(callback); }

 protected:
  virtual bool onArm() = 0;
  virtual bool onDisarm() = 0;
  virtual bool onTakeOff(double altitude_m) = 0;  // returns once airborne at altitude
  virtual bool onLand() = 0;                      // returns once on the ground
  virtual void onEmergencyStop() = 0;
  virtual bool onSendVelocity(const VelocityCommand& command) = 0;

  // For backends: deliver data to the registered callbacks.
  void publishCloud(const PointCloud& sensor_frame, const Pose& sensor_pose) const;
  void publishOdometry(const Odometry& odometry) const;

 private:
  bool transition(PlatformState from, PlatformState via, PlatformState to, const std::function<bool()>& hook);
  mutable std::mutex state_mutex_;
  PlatformState state_ = PlatformState::Disarmed;
  bool transition_in_progress_ = false;  // guarded by state_mutex_; see drone.cpp
  CloudCallback cloud_callback_;
  OdometryCallback odometry_callback_;
};

}  // namespace mavplan
