// The five-thread replanning executive.
//
// Threading protocol
// ------------------
// Threads (all started by run(), all joined before run() returns):
//   cloud      waits on `cloud_cv_` for the latest cloud deposited by the drone's cloud
//              callback, runs the CloudProcessor (perception pipeline) and inserts the result
//              into the map. It is the map's only writer; everyone else reads map->snapshot()
//              (immutable, see map.hpp). Publishes `last_cloud_s_` (atomic) and `clouds_`.
//              With `motion.enabled` it also owns the MotionTracker (fed the raw scan) and
//              publishes the tracked movers to the estimator (`movers`, latest wins, under
//              `movers_mutex`).
//   odometry   wakes at odometry_rate_hz on the drone's clock, copies the latest odometry
//              deposited by the drone's odometry callback into P_current (`pose_`, under
//              `pose_mutex_`) and records the flown trajectory (owned by this thread).
//   estimator  wakes at estimator_rate_hz (or early when the planner posts a result), owns the
//              TrajectoryEstimator, the state machine and the watchdog. It is the only writer
//              of `state_` (atomic, read anywhere) and of the command target (`target_`, under
//              `target_mutex_`); it posts replan requests and takes results (`plan_mutex_`).
//              Movers are evaded here (state `evading`) and wrapped into each cycle's snapshot
//              (predictMovers) before the conflict check; the planner gets the same snapshot
//              with each mover plan_margin_m wider.
//   planner    waits on `plan_cv_` for a request, plans on the request's map snapshot without
//              holding any lock, posts the outcome and notifies the estimator.
//   command    wakes at command_rate_hz on the drone's clock, whatever the planner does: reads
//              P_current and the command target, computes a velocity + yaw-rate command
//              (CommandGenerator, owned by this thread) and sends it; records the commands.
//              It holds position on its own when odometry is stale (a second safety layer).
// Data moves through latest-wins slots (a std::optional under a mutex: a new value overwrites
// an unread one, so a slow consumer never builds a queue), condition variables for waking, and
// atomics for flags and stamps. No lock is held while calling the drone, the map, the pipeline
// or the planner. Every wait is a condition-variable wait (Clock::waitUntil for periodic
// threads); requestStop() sets `stop_` under each mutex and notifies each cv, so no wake-up is
// lost. The event log is the one structure written by several threads: append-only under
// `events_mutex_`.
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/replan_tracker.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace mavplan::executive {

const char* toString(ExecState state) {
  switch (state) {
    case ExecState::Idle:
      return "idle";
    case ExecState::TakingOff:
      return "taking_off";
    case ExecState::Following:
      return "following";
    case ExecState::Replanning:
      return "replanning";
    case ExecState::Hovering:
      return "hovering";
    case ExecState::EmergencyStop:
      return "emergency_stop";
    case ExecState::Evading:
      return "evading";
    case ExecState::Done:
      return "done";
    case ExecState::Failed:
      return "failed";
  }
  return "unknown";
}

namespace {
void requirePositive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0))
    throw std::invalid_argument(std::string("executive: ") + name + " must be a positive number, got " +
                                std::to_string(value));
}
using WallClock = std::chrono::steady_clock;
double wallSeconds(WallClock::time_point a, WallClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

void ExecutiveConfig::validate() const {
  estimator.validate();
  controller.validate();
  motion.validate();
  requirePositive(odometry_rate_hz, "odometry_rate_hz");
  requirePositive(estimator_rate_hz, "estimator_rate_hz");
  requirePositive(keep_flying_min_distance_m, "keep_flying_min_distance_m");
  requirePositive(escape_speed_mps, "escape_speed_mps");
  if (!(std::isfinite(clearance_brake_mps2) && clearance_brake_mps2 >= 0.0))
    throw std::invalid_argument("executive: clearance_brake_mps2 must be >= 0");
  if (!(std::isfinite(evade_time_to_contact_s) && evade_time_to_contact_s >= 0.0))
    throw std::invalid_argument("executive: evade_time_to_contact_s must be >= 0");
  requirePositive(odometry_timeout_s, "odometry_timeout_s");
  requirePositive(cloud_timeout_s, "cloud_timeout_s");
  requirePositive(planner_timeout_s, "planner_timeout_s");
  requirePositive(retry_delay_s, "retry_delay_s");
  requirePositive(mission_timeout_s, "mission_timeout_s");
  requirePositive(first_odometry_timeout_s, "first_odometry_timeout_s");
  if (!(std::isfinite(fail_safe_distance_m) && fail_safe_distance_m >= 0.0))
    throw std::invalid_argument("executive: fail_safe_distance_m must be >= 0");
  // Planned paths keep safety_margin_m; a fail-safe at or above it would fire on them and loop.
  if (fail_safe_distance_m >= estimator.safety_margin_m && fail_safe_distance_m > 0.0)
    throw std::invalid_argument("executive: fail_safe_distance_m (" + std::to_string(fail_safe_distance_m) +
                                ") must be smaller than estimator.safety_margin_m (" +
                                std::to_string(estimator.safety_margin_m) + ")");
  if (backoff_after_failures < 0)
    throw std::invalid_argument("executive: backoff_after_failures must be >= 0");
  requirePositive(backoff_s, "backoff_s");
  if (max_consecutive_failures < 1)
    throw std::invalid_argument("executive: max_consecutive_failures must be >= 1");
  if (!std::isnan(takeoff_altitude_m) && !(std::isfinite(takeoff_altitude_m) && takeoff_altitude_m > 0.0))
    throw std::invalid_argument("executive: takeoff_altitude_m must be > 0");
}

PointCloud transformToWorld(const PointCloud& sensor_frame, const Pose& sensor_pose) {
  PointCloud out;
  out.stamp_s = sensor_frame.stamp_s;
  out.points.reserve(sensor_frame.points.size());
  const Eigen::Matrix3f r = sensor_pose.orientation.normalized().toRotationMatrix().cast<float>();
  const Eigen::Vector3f t = sensor_pose.position.cast<float>();
  for (const Eigen::Vector3f& p : sensor_frame.points)
    if (p.allFinite()) out.points.push_back(r * p + t);
  return out;
}

struct Executive::Impl {
  Impl(std::shared_ptr<DroneInterface> d, std::shared_ptr<ObstacleMap> m, Path3 w, ExecutiveConfig c,
       Replanner r, CloudProcessor p)
      : drone(std::move(d)),
        map(std::move(m)),
        waypoints(std::move(w)),
        config(std::move(c)),
        replanner(std::move(r)),
        processor(std::move(p)) {
    if (!drone) throw std::invalid_argument("executive: no drone");
    if (!map) throw std::invalid_argument("executive: no map");
    if (!replanner) throw std::invalid_argument("executive: no replanner");
    if (!processor) processor = transformToWorld;
    config.validate();
    estimator.emplace(waypoints, config.estimator);  // validates the waypoints
    clock = drone->clock();
  }

  // --- fixed after construction
  std::shared_ptr<DroneInterface> drone;
  std::shared_ptr<ObstacleMap> map;
  Path3 waypoints;
  ExecutiveConfig config;
  Replanner replanner;
  CloudProcessor processor;
  ClockPtr clock;
  std::function<void(const Progress&)> progress;  // set before run()

  std::atomic<bool> stop{false};
  std::atomic<ExecState> state{
      ExecState::Idle};  // written by run() before/after the threads, then the estimator

  // --- drone callbacks -> odometry thread (latest wins)
  std::mutex odom_in_mutex;
  std::condition_variable odom_in_cv;  // also the odometry thread's timer
  std::optional<Odometry> odom_in;
  bool odom_seen = false;  // guarded by odom_in_mutex

  // --- odometry thread -> everyone: P_current
  mutable std::mutex pose_mutex;
  std::optional<Odometry> pose;  // latest odometry taken by the odometry thread

  // --- drone callbacks -> cloud thread (latest wins)
  std::mutex cloud_mutex;
  std::condition_variable cloud_cv;
  std::optional<std::pair<PointCloud, Pose>> cloud_in;
  std::atomic<double> last_cloud_s{-1e300};
  std::atomic<bool> map_ready{false};
  std::atomic<std::size_t> clouds{0};

  // --- cloud thread (owns the tracker) -> estimator: the tracked movers (latest wins)
  std::mutex movers_mutex;
  std::vector<MovingObstacle> movers;

  // --- estimator <-> planner
  std::mutex plan_mutex;
  std::condition_variable plan_cv;
  struct Job {
    ReplanRequest request;
    ObstacleQueryPtr snapshot;
  };
  std::optional<Job> plan_request;
  std::optional<std::pair<std::uint64_t, ReplanOutcome>> plan_result;

  // --- estimator timer (woken early by planner results)
  std::mutex est_mutex;
  std::condition_variable est_cv;
  bool result_posted = false;  // guarded by est_mutex

  // --- estimator -> command thread
  struct CommandTarget {
    std::optional<Vec3> next;
    bool hold = true;
    bool final_target = false;
    double speed_limit_mps = 1e300;
  };
  std::mutex target_mutex;
  CommandTarget target;

  // --- command timer / odometry timer
  std::mutex cmd_mutex;
  std::condition_variable cmd_cv;

  // --- run() waits for the end
  std::mutex end_mutex;
  std::condition_variable end_cv;
  std::string end_reason;  // guarded by end_mutex

  // --- logs, each owned by one thread (read after join), except events
  std::mutex events_mutex;
  std::vector<ExecEvent> events;
  std::vector<TrajectorySample> trajectory;  // odometry thread
  std::vector<CommandSample> commands;       // command thread
  ReplanTracker replans;                     // estimator thread
  std::size_t planner_failures = 0;          // estimator thread

  std::optional<TrajectoryEstimator> estimator;  // estimator thread (after take-off)

  void event(const std::string& type, const std::string& detail, double latency_ms = std::nan(""),
             double planner_ms = std::nan("")) {
    ExecEvent e;
    e.t_s = clock->now_s();
    e.type = type;
    e.detail = detail;
    e.latency_ms = latency_ms;
    e.planner_time_ms = planner_ms;
    std::lock_guard<std::mutex> lock(events_mutex);
    events.push_back(std::move(e));
  }

  void setState(ExecState s, const std::string& why) {
    const ExecState old = state.exchange(s);
    if (old != s)
      event("state", std::string(toString(old)) + " -> " + toString(s) + (why.empty() ? "" : ": " + why));
  }

  void finish(ExecState s, const std::string& why) {
    setState(s, why);
    std::lock_guard<std::mutex> lock(end_mutex);
    if (end_reason.empty()) end_reason = why;
    end_cv.notify_all();
  }

  void requestStop() {
    auto wake = [this](std::mutex& m, std::condition_variable& cv) {
      std::lock_guard<std::mutex> lock(m);
      stop = true;
      cv.notify_all();
    };
    wake(odom_in_mutex, odom_in_cv);
    wake(cloud_mutex, cloud_cv);
    wake(plan_mutex, plan_cv);
    wake(est_mutex, est_cv);
    wake(cmd_mutex, cmd_cv);
    wake(end_mutex, end_cv);
  }

  std::optional<Odometry> currentPose() const {
    std::lock_guard<std::mutex> lock(pose_mutex);
    return pose;
  }

  // ---------------------------------------------------------------- cloud thread
  void cloudLoop() {
    std::optional<MotionTracker> tracker;
    if (config.motion.enabled) tracker.emplace(config.motion);
    while (true) {
      std::pair<PointCloud, Pose> item;
      {
        std::unique_lock<std::mutex> lock(cloud_mutex);
        cloud_cv.wait(lock, [&] { return stop.load() || cloud_in.has_value(); });
        if (stop) return;
        item = std::move(*cloud_in);
        cloud_in.reset();
      }
      try {
        const PointCloud world = processor(item.first, item.second);
        map->insert(world, item.second);
        if (tracker) {
          // The raw scan, not the processed cloud: that one merges scans (smearing movers)
          // and is cropped to the avoid zone (too late to see a mover coming).
          tracker->update(transformToWorld(item.first, item.second), item.second.position);
          std::vector<MovingObstacle> m = tracker->movers();
          std::lock_guard<std::mutex> lock(movers_mutex);
          movers = std::move(m);
        }
        map_ready = true;
        ++clouds;
        last_cloud_s = clock->now_s();
      } catch (const std::exception& e) {
        event("error", std::string("cloud processing: ") + e.what());
      }
    }
  }

  // ---------------------------------------------------------------- odometry thread
  void odometryLoop() {
    const double period = 1.0 / config.odometry_rate_hz;
    double next = clock->now_s();
    while (!stop) {
      std::optional<Odometry> latest;
      {
        std::unique_lock<std::mutex> lock(odom_in_mutex);
        if (clock->waitUntil(odom_in_cv, lock, next, [&] { return stop.load(); })) return;
        latest = odom_in;
        odom_in.reset();
      }
      next += period;
      const double now = clock->now_s();
      if (next < now) next = now + period;  // fell behind (e.g. a slow machine): do not burst
      if (!latest) continue;
      {
        std::lock_guard<std::mutex> lock(pose_mutex);
        pose = latest;
      }
      TrajectorySample s;
      s.t_s = latest->stamp_s;
      s.position = latest->pose.position;
      s.velocity_mps = latest->velocity_mps;
      s.yaw_rad = yawOf(latest->pose);
      trajectory.push_back(s);
    }
  }

  // ---------------------------------------------------------------- planner thread
  void plannerLoop() {
    while (true) {
      Job job;
      {
        std::unique_lock<std::mutex> lock(plan_mutex);
        plan_cv.wait(lock, [&] { return stop.load() || plan_request.has_value(); });
        if (stop) return;
        job = std::move(*plan_request);
        plan_request.reset();
      }
      ReplanOutcome outcome;
      const WallClock::time_point call_start = WallClock::now();
      try {
        outcome = replanner(job.request, job.snapshot);
      } catch (const std::exception& e) {
        outcome = ReplanOutcome{};
        outcome.message = e.what();
      }
      outcome.call_time_s = wallSeconds(call_start, WallClock::now());  // planning + smoothing + checks
      {
        std::lock_guard<std::mutex> lock(plan_mutex);
        plan_result = std::make_pair(job.request.id, std::move(outcome));
      }
      std::lock_guard<std::mutex> lock(est_mutex);
      result_posted = true;
      est_cv.notify_all();
    }
  }

  // ---------------------------------------------------------------- command thread
  void commandLoop() {
    CommandGenerator generator(config.controller);
    const double period = 1.0 / config.controller.command_rate_hz;
    double next = clock->now_s();
    double last = next;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(cmd_mutex);
        if (clock->waitUntil(cmd_cv, lock, next, [&] { return stop.load(); })) return;
      }
      const double now = clock->now_s();
      next += period;
      if (next < now) next = now + period;
      CommandTarget t;
      {
        std::lock_guard<std::mutex> lock(target_mutex);
        t = target;
      }
      const std::optional<Odometry> p = currentPose();
      CommandInput in;
      in.stamp_s = now;
      in.target = t.next;
      in.final_target = t.final_target;
      in.speed_limit_mps = t.speed_limit_mps;
      in.hold = t.hold || !p || now - p->stamp_s > config.odometry_timeout_s;
      if (p) {
        in.position = p->pose.position;
        in.yaw_rad = yawOf(p->pose);
      }
      const VelocityCommand command = generator.compute(in, now - last);
      last = now;
      drone->sendVelocity(command);  // refused (false) unless Flying: nothing else to do then
      commands.push_back(CommandSample{now, command, state.load()});
    }
  }

  // ---------------------------------------------------------------- estimator thread
  void publishTarget(bool hold, const Vec3* p = nullptr, const ObstacleQuery* mapped = nullptr) {
    CommandTarget t;
    if (p)
      t.speed_limit_mps =
          estimator->speedLimit(*p, config.controller.max_speed_mps, config.controller.max_accel_mps2);
    t.next = estimator->next();
    if (p && mapped && t.next && config.clearance_brake_mps2 > 0.0)
      t.speed_limit_mps = std::min(
          t.speed_limit_mps, brakingSpeedLimit(*p, *t.next, *mapped, config.estimator.body,
                                               config.fail_safe_distance_m, config.clearance_brake_mps2));
    t.final_target = estimator->nextIsFinal();
    t.hold = hold || !t.next;
    std::lock_guard<std::mutex> lock(target_mutex);
    target = t;
  }

  // Back away from the nearest obstacle at escape speed (safety.hpp: escapeTarget).
  void publishEscape(const Vec3& p, const ObstacleQueryPtr& snapshot, const std::deque<Vec3>& flown) {
    CommandTarget t;
    if (const auto next = escapeTarget(p, snapshot.get(), flown)) {
      t.next = *next;
      t.hold = false;
      t.speed_limit_mps = config.escape_speed_mps;
    }
    std::lock_guard<std::mutex> lock(target_mutex);
    target = t;
  }

  // What blocks the conflicting stretch: the map itself, or only a mover's prediction.
  std::string conflictCause(const EstimatorUpdate& u, const ObstacleQuery& mapped) const {
    const RobotBody body = u.conflict_plain_body
                               ? config.estimator.body
                               : inflated(config.estimator.body, config.estimator.safety_margin_m);
    const Vec3& c = u.conflict_to;
    char at[64];
    std::snprintf(at, sizeof at, " at %.2f %.2f %.2f", c.x(), c.y(), c.z());
    return (mapped.isSegmentFree(u.conflict_from, u.conflict_to, body) ? "predicted mover"
                                                                       : "mapped obstacle") +
           std::string(u.conflict_plain_body ? ", plain body" : "") + at;
  }

  // Away from a mover at evade speed (zero direction: every way is blocked, hold).
  void publishEvasion(const Vec3& p, const Vec3& direction) {
    CommandTarget t;
    if (direction.norm() > 1e-6) {
      t.next = p + 2.0 * direction.normalized();
      t.hold = false;
      t.speed_limit_mps = config.motion.evade_speed_mps;
    }
    std::lock_guard<std::mutex> lock(target_mutex);
    target = t;
  }

  void estimatorLoop() {
    TrajectoryEstimator& est = *estimator;
    const double period = 1.0 / config.estimator_rate_hz;
    const double start_s = clock->now_s();
    double next = start_s;
    double next_progress = start_s;
    double retry_at = -1e300;
    bool emergency_until_clear = false;
    int consecutive_failures = 0;
    std::deque<Vec3> flown;  // recent positions, 0.25 m apart, for the escape direction
    double last_clearance = std::numeric_limits<double>::infinity(), last_clearance_s = 0.0;

    double backoff_until = -1e300;
    auto failure = [&](const std::string& why, double now) {
      ++planner_failures;
      ++consecutive_failures;
      retry_at = now + config.retry_delay_s;
      // Retrying from the same spot on the same map tends to fail the same way (a start boxed
      // in by the margin, a goal in a pocket): every few failures, back off along the flown path
      // first so the next request starts elsewhere.
      if (config.backoff_after_failures > 0 && consecutive_failures % config.backoff_after_failures == 0) {
        backoff_until = now + config.backoff_s;
        retry_at = std::max(retry_at, backoff_until);
      }
      event("replan_failed", why);
      if (consecutive_failures >= config.max_consecutive_failures) {
        finish(ExecState::Failed,
               std::to_string(consecutive_failures) + " consecutive replan failures: " + why);
        return;
      }
      setState(ExecState::Hovering, why);
    };

    while (true) {
      {
        std::unique_lock<std::mutex> lock(est_mutex);
        clock->waitUntil(est_cv, lock, next, [&] { return stop.load() || result_posted; });
        if (stop) return;
        result_posted = false;
      }
      const double now = clock->now_s();
      if (now >= next) next += period;
      if (next < now) next = now + period;
      const ExecState current = state.load();
      if (current == ExecState::Done || current == ExecState::Failed) continue;
      if (now - start_s > config.mission_timeout_s) {
        finish(ExecState::Failed, "mission timeout");
        continue;
      }

      // 1. The planner's answer, if any.
      std::optional<std::pair<std::uint64_t, ReplanOutcome>> result;
      {
        std::lock_guard<std::mutex> lock(plan_mutex);
        result.swap(plan_result);
      }
      const std::optional<Odometry> odom = currentPose();
      if (result && replans.isAnswer(result->first)) {
        const ReplanOutcome& outcome = result->second;
        const Vec3 here = odom ? odom->pose.position : replans.inFlight()->start;
        const bool applied = outcome.solved && est.applyReplan(result->first, outcome.path, here);
        if (!applied) est.replanFailed(result->first);
        const ReplanRecord& record = replans.answered(outcome, applied, now, WallClock::now());
        if (applied) {
          consecutive_failures = 0;
          event("replan",
                "id " + std::to_string(record.id) + ", " + std::to_string(outcome.path.size()) + " points" +
                    (outcome.solved_by.empty() ? "" : ", by " + outcome.solved_by) + ", margin " +
                    std::to_string(outcome.margin_m) + " m" + ", call " +
                    std::to_string(1e3 * outcome.call_time_s) + " ms",
                record.latency_ms, record.planner_time_ms);
          if (state.load() == ExecState::Replanning) setState(ExecState::Following, "new T_online in use");
        } else {
          failure("planner: " + (outcome.message.empty() ? std::string("no solution") : outcome.message),
                  now);
        }
      }
      if (state.load() == ExecState::Failed) continue;

      // 2. The watchdog.
      ObstacleQueryPtr snapshot = map_ready ? map->snapshot() : nullptr;
      WatchdogInput w;
      w.now_s = now;
      w.last_odometry_s = odom ? odom->stamp_s : -1e300;
      w.last_cloud_s = last_cloud_s;
      w.replan_pending = replans.inFlight().has_value();
      w.replan_wall_age_s = replans.inFlightAgeS(WallClock::now());
      if (odom && snapshot) w.clearance_m = snapshot->clearance(odom->pose.position, config.estimator.body);
      WatchdogVerdict verdict = checkWatchdog(w, config);
      // An obstacle closing in faster than the vehicle moves (a mover): evade before contact.
      if (verdict == WatchdogVerdict::Ok && odom &&
          closingIn(last_clearance, w.clearance_m, now - last_clearance_s, odom->velocity_mps.norm(),
                    config.evade_time_to_contact_s)) {
        verdict = WatchdogVerdict::FailSafe;
        w.clearance_m = std::min(w.clearance_m, config.fail_safe_distance_m);  // also gates the exit
      }
      last_clearance = odom && snapshot ? snapshot->clearance(odom->pose.position, config.estimator.body)
                                        : std::numeric_limits<double>::infinity();
      last_clearance_s = now;
      // 2b. A mover closing in: evade. This comes before the fail-safe, which would otherwise
      // stop the vehicle (or back it away along its flown path) in front of the very mover
      // whose points are in the map next to the body.
      std::vector<MovingObstacle> tracked;
      if (config.motion.enabled && snapshot && odom && verdict != WatchdogVerdict::StaleOdometry) {
        {
          std::lock_guard<std::mutex> lock(movers_mutex);
          tracked = movers;
        }
        // Escape directions keep the safety margin from mapped obstacles, like planned paths.
        const EvasionDecision evasion =
            chooseEvasion(odom->pose.position, odom->velocity_mps, tracked, now, config.estimator.body,
                          snapshot.get(), config.motion, config.estimator.safety_margin_m);
        if (evasion.evade) {
          if (state.load() != ExecState::Evading)
            setState(ExecState::Evading, "mover " + std::to_string(evasion.mover_id) + " due within " +
                                             std::to_string(evasion.predicted_gap_m) + " m in " +
                                             std::to_string(evasion.time_to_closest_s) + " s");
          emergency_until_clear = false;
          publishEvasion(odom->pose.position, evasion.direction);
          continue;
        }
        if (state.load() == ExecState::Evading)
          setState(replans.inFlight() ? ExecState::Replanning : ExecState::Following, "mover passed");
      }
      if (verdict == WatchdogVerdict::FailSafe) {
        if (state.load() != ExecState::EmergencyStop)
          setState(ExecState::EmergencyStop,
                   "obstacle " + std::to_string(w.clearance_m) + " m from the body");
        emergency_until_clear = true;
      }
      if (emergency_until_clear) {
        // Stop, then back away from the nearest obstacle (hovering next to a trunk would never
        // clear, and a moving obstacle would hit a vehicle that only hovers). Resume only with
        // some room (hysteresis), through a replan from where it stopped.
        if (!odom || w.clearance_m < 1.5 * config.fail_safe_distance_m + 0.1) {
          if (odom && verdict != WatchdogVerdict::StaleOdometry)
            publishEscape(odom->pose.position, snapshot, flown);
          else
            publishTarget(true);
          continue;
        }
        emergency_until_clear = false;
        setState(ExecState::Hovering, "clear again");
      }
      if (verdict == WatchdogVerdict::StaleOdometry || verdict == WatchdogVerdict::StaleClouds) {
        setState(ExecState::Hovering, toString(verdict));
        publishTarget(true);
        continue;
      }
      if (verdict == WatchdogVerdict::PlannerTimeout && replans.inFlight()) {
        est.replanFailed(replans.abandon());  // its late answer will be ignored as stale
        failure("planner timeout", now);
        if (state.load() == ExecState::Failed) continue;
      }
      const Vec3 p = odom->pose.position;
      if (flown.empty() || (flown.back() - p).norm() > 0.25) {
        flown.push_back(p);
        if (flown.size() > 40) flown.pop_front();
      }

      if (now < backoff_until) {
        publishEscape(p, snapshot, flown);
        continue;
      }

      // 2c. The rest sees the movers predicted along their velocity.
      const ObstacleQueryPtr mapped = snapshot;
      if (config.motion.enabled && snapshot)
        snapshot = predictMovers(snapshot, tracked, p, now, config.motion);

      // 3. The estimator: window, pops, conflict check (no new request while retry waits).
      const bool may_request = now >= retry_at;
      const ObstacleQuery* checked = may_request || est.replanPending() ? snapshot.get() : nullptr;
      const EstimatorUpdate update = est.update(p, checked);
      if (checked && !update.conflict) replans.conflictGone();
      if (update.done) {
        publishTarget(true);
        finish(ExecState::Done, "goal reached");
        continue;
      }
      if (!update.error.empty()) {
        failure(update.error, now);
        publishTarget(true);
        continue;
      }
      if (update.request) {
        replans.posted(*update.request, WallClock::now());
        event("conflict", "obstacle " + std::to_string(update.conflict_distance_m) +
                              " m ahead on T_online (" + conflictCause(update, *mapped) + "); request " +
                              std::to_string(update.request->id));
        // The planner keeps plan_margin_m more from each mover than the check asks for: a
        // path grazing a prediction is in conflict again as soon as the mover moves on.
        ObstacleQueryPtr plan_snapshot = snapshot;
        if (config.motion.enabled && mapped && !tracked.empty())
          plan_snapshot =
              predictMovers(mapped, std::move(tracked), p, now, config.motion, config.motion.plan_margin_m);
        {
          std::lock_guard<std::mutex> lock(plan_mutex);
          plan_request = Job{*update.request, plan_snapshot};
        }
        plan_cv.notify_all();
        setState(ExecState::Replanning, "conflict on T_online");
      }
      ExecState s = state.load();
      if (s == ExecState::Hovering && now >= retry_at && !update.conflict) {
        setState(ExecState::Following, "resume");
        s = ExecState::Following;
      }
      bool hold = s == ExecState::Hovering || s == ExecState::EmergencyStop;
      if (update.conflict)
        hold = hold || !(config.keep_flying_while_replanning &&
                         update.conflict_distance_m > config.keep_flying_min_distance_m);
      if (s == ExecState::Replanning && !config.keep_flying_while_replanning) hold = true;
      publishTarget(hold, &p, mapped.get());

      if (progress && now >= next_progress) {
        next_progress = now + 1.0;
        progress(Progress{now, est.distanceToGo(p), replans.applied(), s});
      }
    }
  }

  ExecutiveResult run() {
    ExecutiveResult result;
    result.target = estimator->target();
    drone->setOdometryCallback([this](const Odometry& o) {
      std::lock_guard<std::mutex> lock(odom_in_mutex);
      odom_in = o;
      odom_seen = true;
      odom_in_cv.notify_all();  // wakes only a run() waiting for the first odometry
    });
    drone->setCloudCallback([this](const PointCloud& c, const Pose& p) {
      std::lock_guard<std::mutex> lock(cloud_mutex);
      cloud_in = std::make_pair(c, p);
      cloud_cv.notify_all();
    });
    drone->start();
    std::thread cloud_thread([this] { cloudLoop(); });
    std::thread odometry_thread;
    std::thread estimator_thread, planner_thread, command_thread;
    auto end = [&](ExecState s, const std::string& why) {
      if (state.load() != ExecState::Done && state.load() != ExecState::Failed) finish(s, why);
    };
    try {
      bool have_odometry = false;
      {
        std::unique_lock<std::mutex> lock(odom_in_mutex);
        const double deadline = clock->now_s() + config.first_odometry_timeout_s;
        clock->waitUntil(odom_in_cv, lock, deadline, [&] { return stop.load() || odom_seen; });
        have_odometry = odom_seen;
      }
      if (!have_odometry) {
        end(ExecState::Failed, stop ? "stopped" : "no odometry from the drone");
      } else {
        odometry_thread = std::thread([this] { odometryLoop(); });
        setState(ExecState::TakingOff, "");
        const double altitude = std::isnan(config.takeoff_altitude_m) ? estimator->target().front().z()
                                                                      : config.takeoff_altitude_m;
        if (!drone->arm() && drone->state() != PlatformState::Landed) {
          end(ExecState::Failed, std::string("arm refused in state ") + toString(drone->state()));
        } else if (!drone->takeOff(altitude)) {
          end(ExecState::Failed, std::string("take-off refused in state ") + toString(drone->state()));
        } else {
          result.takeoff_s = clock->now_s();
          setState(ExecState::Following, "airborne");
          command_thread = std::thread([this] { commandLoop(); });
          planner_thread = std::thread([this] { plannerLoop(); });
          estimator_thread = std::thread([this] { estimatorLoop(); });
          std::unique_lock<std::mutex> lock(end_mutex);
          end_cv.wait(lock, [&] { return stop.load() || !end_reason.empty(); });
        }
      }
    } catch (const std::exception& e) {
      end(ExecState::Failed, e.what());
    }
    if (state.load() != ExecState::Done && state.load() != ExecState::Failed)
      end(ExecState::Failed, "stopped");
    result.end_s = clock->now_s();
    requestStop();
    for (std::thread* t :
         {&estimator_thread, &command_thread, &planner_thread, &odometry_thread, &cloud_thread})
      if (t->joinable()) t->join();
    // Hover, then hand the vehicle back on the ground.
    if (drone->state() == PlatformState::Flying) {
      drone->sendVelocity(VelocityCommand{clock->now_s(), Vec3::Zero(), 0.0});
      if (state.load() == ExecState::Done) drone->land();
    }
    drone->stop();
    result.final_state = state.load();
    {
      std::lock_guard<std::mutex> lock(end_mutex);
      result.reason = end_reason;
    }
    {
      std::lock_guard<std::mutex> lock(events_mutex);
      result.events = events;
    }
    result.trajectory = std::move(trajectory);
    result.commands = std::move(commands);
    result.replans = replans.takeRecords();
    result.clouds = clouds;
    result.planner_failures = planner_failures;
    return result;
  }
};

Executive::Executive(std::shared_ptr<DroneInterface> drone, std::shared_ptr<ObstacleMap> map, Path3 waypoints,
                     ExecutiveConfig config, Replanner replanner, CloudProcessor processor)
    : impl_(std::make_unique<Impl>(std::move(drone), std::move(map), std::move(waypoints), std::move(config),
                                   std::move(replanner), std::move(processor))) {}

Executive::~Executive() = default;

ExecutiveResult Executive::run() { return impl_->run(); }
void Executive::requestStop() { impl_->requestStop(); }
void Executive::setProgressCallback(std::function<void(const Progress&)> callback) {
  impl_->progress = std::move(callback);
}
ExecState Executive::state() const { return impl_->state.load(); }

}  // namespace mavplan::executive
