#pragma once
// The paper's five-thread replanning executive (clouds -> pipeline -> map; odometry -> P_current;
// trajectory estimator; planner; command publisher) with an explicit state machine and a safety
// watchdog. The threading protocol is documented at the top of executive.cpp.
#include <mavplan/drone.hpp>
#include <mavplan/executive/command_generator.hpp>
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/executive/safety.hpp>
#include <mavplan/executive/trajectory_estimator.hpp>
#include <mavplan/map.hpp>
#include <mavplan/stats.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace mavplan::executive {

enum class ExecState {
  Idle,
  TakingOff,
  Following,
  Replanning,
  Hovering,
  EmergencyStop,
  Evading,
  Done,
  Failed
};
const char* toString(ExecState state);

struct ExecutiveConfig {
  EstimatorConfig estimator;
  ControllerConfig controller;
  // Moving obstacles: tracked from the scans, predicted in the conflict check and the planner,
  // evaded when one closes in. enabled = false: the paper (every obstacle static).
  MotionConfig motion;
  double odometry_rate_hz = 15.0;                                        // the paper's P_current update rate
  double estimator_rate_hz = 20.0;                                       // estimator cycles per second
  double takeoff_altitude_m = std::numeric_limits<double>::quiet_NaN();  // NaN: the first waypoint's z
  // Paper: zero velocity while a replan is in flight. true: keep flying the old path while the
  // first conflict on it is further than keep_flying_min_distance_m ahead.
  bool keep_flying_while_replanning = false;
  double keep_flying_min_distance_m = 2.5;
  double fail_safe_distance_m = 0.2;  // mapped obstacle closer than this to the body: stop (< safety margin)
  double escape_speed_mps = 0.5;      // then back away from it at this speed until clear
  double escape_timeout_s = 30.0;     // an escape not clear after this long fails the mission (hover)
  // Speed toward the nearest mapped obstacle is capped so the vehicle could stop, braking at
  // this deceleration, before it is fail_safe_distance_m away (0: no cap). Below the
  // controller's limit: the vehicle's response lags its commands.
  double clearance_brake_mps2 = 1.0;
  // A mapped obstacle closing in (faster than the vehicle's own speed explains) that would touch
  // within this time also triggers the fail-safe escape. 0 (default) disables: in 8 seeds of
  // forest_moving it did not reduce collisions (docs/fly/README.md).
  double evade_time_to_contact_s = 0.0;
  // Allowance for a cloud's way into the map (perception + insertion) in the speed cap
  // (speed_cap.hpp). Measured medians: 1-4 ms (pipeline + R-tree or OctoMap insertion), 38 ms
  // for OctoMap fed the raw scan (docs/REPRODUCTION.md); 0.1 s leaves room for a loaded machine.
  double sensing_latency_s = 0.1;
  // Odometry or clouds stale this long (clock seconds, continuously): the mission fails and
  // the vehicle lands where it is ("land"), is handed to the autopilot's emergency
  // ("emergency"), or keeps hovering ("hover").
  double loss_timeout_s = 10.0;
  std::string on_persistent_loss = "land";
  // Odometry jumping this far beyond what its velocity explains: hover for odometry_jump_hold_s
  // (the map is rebuilt from scans in the new frame meanwhile). 0: no check.
  double odometry_jump_m = 1.0;
  double odometry_jump_hold_s = 1.0;
  double odometry_timeout_s = 0.5;    // clock seconds without odometry: hover
  double cloud_timeout_s = 1.5;       // clock seconds without a cloud: hover (blind)
  double planner_timeout_s = 2.0;     // wall seconds for one replan before it counts as failed
  double retry_delay_s = 0.5;         // clock seconds hovering after a failure before retrying
  int max_consecutive_failures = 40;  // then the mission fails
  int backoff_after_failures = 3;     // every this many consecutive failures back off (0: never)
  double backoff_s = 1.5;             // clock seconds backing off along the flown path (escape speed)
  double mission_timeout_s = 600.0;   // clock seconds from take-off
  double first_odometry_timeout_s = 10.0;
  // One thread steps the simulation and the executive in a fixed order on simulated time, so a
  // seed replays byte for byte (executive.cpp: flyLockStep); needs a drone that can be stepped.
  // Latencies are not measured this way: the real-time threads are.
  bool lock_step = false;
  void validate() const;  // std::invalid_argument naming the bad field
};

class SpeedProfile;  // speed_profile.hpp

// A replan: the request plus the map snapshot it was found in -> the smoothed T_projected.
struct ReplanOutcome {
  bool solved = false;
  Path3 path;                   // smoothed, request.start -> request.goal
  double planner_time_s = 0.0;  // wall time inside the planner
  double call_time_s = 0.0;     // wall time of the whole replanner call (set by the executive)
  std::string solved_by;        // the planner id that found `path`
  double margin_m = 0.0;        // the safety margin the path was planned with (less near a tight start)
  std::string message;
  // A space-time plan: `path` flown on this schedule (null: at the usual speed).
  std::shared_ptr<const SpeedProfile> profile;
  // A retreat (space_time.hpp): `profile` covers only the way to the waiting place, where `path`
  // turns back.
  bool retreat = false;
};
using Replanner = std::function<ReplanOutcome(const ReplanRequest&, const ObstacleQueryPtr& snapshot)>;

// Sensor-frame cloud + sensor pose -> world-frame cloud for the map (the perception pipeline).
using CloudProcessor = std::function<PointCloud(const PointCloud& sensor_frame, const Pose& sensor_pose)>;
// The default processor: transform to the world frame, nothing else.
PointCloud transformToWorld(const PointCloud& sensor_frame, const Pose& sensor_pose);

struct ExecEvent {
  double t_s = 0.0;  // clock
  std::string type;  // state, conflict, replan, replan_failed, watchdog, error, ...
  std::string detail;
  double latency_ms =
      std::numeric_limits<double>::quiet_NaN();  // conflict first found -> new T_online in use (wall)
  double planner_time_ms = std::numeric_limits<double>::quiet_NaN();  // inside the planner (wall)
};

struct TrajectorySample {
  double t_s = 0.0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  double yaw_rad = 0.0;
};

struct CommandSample {
  double t_s = 0.0;
  VelocityCommand command;
  ExecState state = ExecState::Idle;
  bool hold = false;  // a hover command (braking to zero at the controller's acceleration)
};

struct ReplanRecord {
  std::uint64_t id = 0;
  double t_s = 0.0;
  bool solved = false;
  Path3 path;
  // Wall time from the conflict's first detection (the first request of a chain of failed or
  // timed-out attempts, the hover before each retry included) to this T_online in use.
  double latency_ms = std::numeric_limits<double>::quiet_NaN();
  double request_latency_ms = std::numeric_limits<double>::quiet_NaN();  // this request only
  double planner_time_ms = std::numeric_limits<double>::quiet_NaN();
};

// One estimator cycle: when (clock) and how long its work took (wall, waiting excluded).
struct CycleSample {
  double t_s = 0.0;
  float wall_ms = 0.0f;
  // Following cycles only (else NaN): P_current's distance from the path being followed
  // (TrajectoryEstimator::crossTrackError), how closely the vehicle tracks its plan.
  float cross_track_m = std::numeric_limits<float>::quiet_NaN();
};

// Where a flight's samples go as they arise (Executive::setRecordSink). Without a sink the
// Executive keeps them in ExecutiveResult (tests, short flights); with one they stream to it,
// ExecutiveResult's trajectory, commands, cycles and events stay empty and only the last
// kKeptReplanPaths replans keep their paths, so memory stays flat however long the flight.
// Called at once from several threads (trajectory: odometry; command: command; cycle:
// estimator; event: any; tookOff and ended: run()'s), so an implementation locks its own state.
class FlightRecordSink {
 public:
  static constexpr std::size_t kKeptReplanPaths = 200;
  virtual ~FlightRecordSink() = default;
  virtual void trajectory(const TrajectorySample& sample) = 0;
  virtual void command(const CommandSample& sample) = 0;
  virtual void cycle(const CycleSample& sample) = 0;
  virtual void event(const ExecEvent& event) = 0;
  virtual void tookOff(double t_s) = 0;  // clock; airborne from here
  virtual void ended(double t_s) = 0;    // clock; the flight is over (hover commands may follow)
};

struct ExecutiveResult {
  ExecState final_state = ExecState::Idle;
  std::string reason;  // why it ended
  Path3 target;        // T_target
  std::vector<ExecEvent> events;
  std::vector<TrajectorySample> trajectory;
  std::vector<CommandSample> commands;
  std::vector<ReplanRecord> replans;
  std::vector<CycleSample> cycles;      // every estimator cycle (20 Hz: 72,000 an hour)
  double takeoff_s = 0.0, end_s = 0.0;  // clock
  std::size_t clouds = 0;
  std::size_t planner_failures = 0;
  std::size_t timed_replans = 0;    // applied space-time plans (speed_profile.hpp)
  double waited_s = 0.0;            // clock time standing still on their schedules
  std::size_t retreat_replans = 0;  // applied space-time retreats (space_time.hpp)
  Percentiles cloud_to_map_ms;      // a scan's stamp to its points in the map (wall), every scan
};

struct Progress {
  double t_s = 0.0;
  double distance_to_go_m = 0.0;
  std::size_t replans = 0;
  ExecState state = ExecState::Idle;
};

class Executive {
 public:
  Executive(std::shared_ptr<DroneInterface> drone, std::shared_ptr<ObstacleMap> map, Path3 waypoints,
            ExecutiveConfig config, Replanner replanner, CloudProcessor processor = transformToWorld);
  ~Executive();
  Executive(const Executive&) = delete;
  Executive& operator=(const Executive&) = delete;

  // Flies the mission: starts the drone and the five threads, takes off, follows, returns when
  // done, failed, timed out or stopped. Call once.
  ExecutiveResult run();
  // From any thread (e.g. a signal watcher): ends run() soon, with the vehicle hovering.
  void requestStop();
  // Called from the estimator thread about once per clock second.
  void setProgressCallback(std::function<void(const Progress&)> callback);
  // Before run(): stream the flight record to `sink` instead of keeping it (FlightRecordSink).
  void setRecordSink(std::shared_ptr<FlightRecordSink> sink);
  // Before run(): told the tracked movers after every scan (motion.enabled), from the cloud
  // thread (lock-step: run()'s), so it must be quick and lock its own state.
  void setMoverObserver(std::function<void(const std::vector<MovingObstacle>&)> observer);
  ExecState state() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavplan::executive
