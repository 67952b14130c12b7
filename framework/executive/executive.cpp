// The five-thread replanning executive.
//
// Threading protocol
// ------------------
// Threads (all started by run(), all joined before run() returns):
//   cloud      waits on `cloud_in` for the latest cloud deposited by the drone's cloud
//              callback, runs the CloudProcessor (perception pipeline) and inserts the result
//              into the map. It is the map's only writer; everyone else reads map->snapshot()
//              (immutable, see map.hpp). Publishes `last_cloud_s_` (atomic) and `clouds_`.
//              With `motion.enabled` it also owns the MotionTracker (fed the raw scan) and
//              publishes the tracked movers to the estimator (`movers`).
//   odometry   wakes at odometry_rate_hz on the drone's clock, copies the latest odometry
//              deposited by the drone's odometry callback (`odom_in`) into P_current (`pose`)
//              and records the flown trajectory (owned by this thread).
//   estimator  wakes at estimator_rate_hz (or early when the planner posts a result), owns the
//              TrajectoryEstimator, the state machine's memory (state_machine.hpp: each cycle
//              gathers inputs, step() decides, the thread carries the command out), the
//              watchdog inputs and the ReplanTracker. It is the only writer of `state_`
//              (atomic, read anywhere) after take-off and of the command target (`target`);
//              it posts replan requests (`plan_request`) and takes results (`plan_result`).
//              Movers are evaded here (state `evading`) and wrapped into each cycle's snapshot
//              (predictMovers) before the conflict check; the planner gets the same snapshot
//              with each mover plan_margin_m wider.
//   planner    waits on `plan_request`, plans on the request's map snapshot without
//              holding any lock, posts the outcome and notifies the estimator.
//   command    wakes at command_rate_hz on the drone's clock, whatever the planner does: reads
//              P_current and the command target, computes a velocity + yaw-rate command
//              (CommandGenerator, owned by this thread) and sends it; records the commands.
//              It holds position on its own when odometry is stale (a second safety layer).
// Data moves through latest-wins slots (LatestSlot, latest_slot.hpp: a new value overwrites an
// unread one, so a slow consumer never builds a queue; the waiting readers wake on a put or on
// close()), a timer condition variable for the periodic threads, the estimator's wake-up (a
// planner result), and atomics for flags and stamps. No lock is held while calling the drone, the map, the
// pipeline or the planner. Every wait is a condition-variable wait (Clock::waitUntil for periodic threads);
// requestStop() sets `stop_` under each mutex and notifies each cv, and closes the slots threads wait on, so
// no wake-up is lost. The event log is the one structure written by several threads: append-only under
// `events_mutex_`. With a FlightRecordSink (setRecordSink, before run()) every thread hands its
// samples to the sink instead of its own log; the sink locks its own state.
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/mover_mask.hpp>
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/replan_tracker.hpp>
#include <mavplan/executive/safety.hpp>
#include <mavplan/executive/space_time.hpp>
#include <mavplan/executive/state_machine.hpp>
#include <mavplan/flight_view.hpp>
#include <mavplan/latest_slot.hpp>
#include <mavplan/path_check.hpp>
#include <mavplan/stats.hpp>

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
#include <utility>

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
using WallClock = std::chrono::steady_clock;
double wallSeconds(WallClock::time_point a, WallClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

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
    config.estimator.avoid_zone_ends_at_cusp = config.motion.enabled && config.motion.space_time_retreat;
    viewer = dynamic_cast<FlightViewer*>(drone.get());
    estimator.emplace(waypoints, config.estimator);  // validates the waypoints
    clock = drone->clock();
    if (config.lock_step && !drone->lockStepCapable())
      throw std::invalid_argument(
          "executive.lock_step: this drone cannot be stepped (only a simulator can: mavplan::SimDrone with "
          "lock_step: true)");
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

  // Hand-offs between threads, each a latest-wins slot (latest_slot.hpp): writer -> reader.
  LatestSlot<Odometry> odom_in;  // drone callback -> odometry thread (and run()'s first wait)
  LatestSlot<Odometry> pose;     // odometry thread -> everyone: P_current
  LatestSlot<std::pair<PointCloud, Pose>> cloud_in;  // drone callback -> cloud thread
  std::atomic<double> last_cloud_s{-1e300};
  std::atomic<double> jump_hold_until_s{-1e300};  // odometry thread -> estimator (odometry jumps)
  std::atomic<bool> map_ready{false};
  std::atomic<std::size_t> clouds{0};

  LatestSlot<std::vector<MovingObstacle>> movers;  // cloud thread (owns the tracker) -> estimator
  struct Job {
    ReplanRequest request;
    ObstacleQueryPtr snapshot;
    std::optional<SpaceTimeInput> space_time;  // movers to time a path against (motion.space_time)
  };
  LatestSlot<Job> plan_request;                                     // estimator -> planner
  LatestSlot<std::pair<std::uint64_t, ReplanOutcome>> plan_result;  // planner -> estimator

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
  LatestSlot<CommandTarget> target{CommandTarget{}};  // estimator -> command thread

  // --- the periodic threads' timer (odometry, command): woken only by requestStop()
  std::mutex timer_mutex;
  std::condition_variable timer_cv;

  // --- run() waits for the end
  std::mutex end_mutex;
  std::condition_variable end_cv;
  std::string end_reason;  // guarded by end_mutex

  // --- logs, each owned by one thread (read after join), except events
  std::mutex events_mutex;
  std::vector<ExecEvent> events;
  std::shared_ptr<FlightRecordSink> sink;  // set before run(); then the logs below stay empty
  std::function<void(const std::vector<MovingObstacle>&)> mover_observer;  // set before run()
  FlightViewer* viewer = nullptr;               // the drone, when it displays the executive's work
  double next_view_s = -1e300;                  // estimator thread
  bool target_shown = false;                    // estimator thread
  std::optional<Path3> unshown_projected;       // estimator thread
  std::vector<TrajectorySample> trajectory;     // odometry thread
  std::optional<TrajectorySample> last_sample;  // odometry thread (the jump check)
  std::vector<CommandSample> commands;          // command thread
  std::vector<CycleSample> cycles;              // estimator thread
  StreamingPercentiles cloud_to_map_ms;         // cloud thread
  ReplanTracker replans;                        // estimator thread
  std::size_t planner_failures = 0;             // estimator thread
  // The schedule of the space-time plan being flown (null: none), what it has done, and the last
  // published speed limit. Estimator thread.
  std::shared_ptr<const SpeedProfile> timed_plan;
  bool timed_retreat = false;  // timed_plan is a retreat's way to its waiting place (space_time.hpp)
  std::size_t timed_replans = 0, retreat_replans = 0;
  double waited_s = 0.0;
  double last_speed_limit_mps = 0.0;

  std::optional<TrajectoryEstimator> estimator;  // estimator thread (after take-off)

  void event(const std::string& type, const std::string& detail, double latency_ms = std::nan(""),
             double planner_ms = std::nan("")) {
    ExecEvent e;
    e.t_s = clock->now_s();
    e.type = type;
    e.detail = detail;
    e.latency_ms = latency_ms;
    e.planner_time_ms = planner_ms;
    if (sink) return sink->event(e);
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
    odom_in.close();
    cloud_in.close();
    plan_request.close();
    wake(est_mutex, est_cv);
    wake(timer_mutex, timer_cv);
    wake(end_mutex, end_cv);
  }

  // P_current at `now_s`: the latest odometry carried forward by its velocity over its age (at
  // most the odometry timeout), so late odometry (a slow link, a busy machine) does not steer
  // the vehicle from where it was. The stamp stays the message's: the watchdog judges it.
  std::optional<Odometry> currentPose(double now_s) const {
    std::optional<Odometry> o = pose.latest();
    if (o)
      o->pose.position += o->velocity_mps * std::clamp(now_s - o->stamp_s, 0.0, config.odometry_timeout_s);
    return o;
  }

  // ---------------------------------------------------------------- cloud thread
  // The cloud thread's own state: the empty-scan count and the movers' tracker.
  struct CloudWork {
    std::size_t empty_scans = 0;
    std::optional<MotionTracker> tracker;
  };
  CloudWork cloudWork() const {
    CloudWork work;
    if (config.motion.enabled) work.tracker.emplace(config.motion);
    return work;
  }

  void cloudLoop() {
    CloudWork work = cloudWork();
    while (true) {
      std::optional<std::pair<PointCloud, Pose>> taken = cloud_in.waitTake();
      if (!taken || stop) return;
      processCloud(*taken, work);
    }
  }

  // One scan into the map (and the tracker).
  void processCloud(std::pair<PointCloud, Pose>& item, CloudWork& work) {
    // A scan without one finite point is no news: a lidar always sees something (the ground
    // at the least), so an empty or all-NaN scan is a failing sensor, never free space. It
    // does not count as a fresh cloud (the watchdog hovers the vehicle when they go on).
    const auto& pts = item.first.points;
    if (std::none_of(pts.begin(), pts.end(), [](const Eigen::Vector3f& p) { return p.allFinite(); })) {
      if (work.empty_scans++ == 0) event("watchdog", "a scan without a finite point: not counted as fresh");
      return;
    }
    try {
      const PointCloud world = processor(item.first, item.second);
      map->insert(world, item.second);
      // Scan stamp -> in the map, in wall ms (the stamp is on the drone's clock).
      cloud_to_map_ms.add(1e3 * (clock->now_s() - item.first.stamp_s) / clock->realTimeFactor());
      if (work.tracker) {
        // The raw scan, not the processed cloud: that one merges scans (smearing movers)
        // and is cropped to the avoid zone (too late to see a mover coming).
        work.tracker->update(transformToWorld(item.first, item.second), item.second.position);
        std::vector<MovingObstacle> tracked = work.tracker->movers();
        if (mover_observer) mover_observer(tracked);
        movers.put(std::move(tracked));
      }
      map_ready = true;
      ++clouds;
      last_cloud_s = clock->now_s();
    } catch (const std::exception& e) {
      event("error", std::string("cloud processing: ") + e.what());
    }
  }

  // ---------------------------------------------------------------- odometry thread
  void odometryLoop() {
    const double period = 1.0 / config.odometry_rate_hz;
    double next = clock->now_s();
    while (!stop) {
      {
        std::unique_lock<std::mutex> lock(timer_mutex);
        if (clock->waitUntil(timer_cv, lock, next, [&] { return stop.load(); })) return;
      }
      next += period;
      const double now = clock->now_s();
      if (next < now) next = now + period;  // fell behind (e.g. a slow machine): do not burst
      odometryTick();
    }
  }

  // The latest odometry, if any, checked for jumps and made P_current.
  void odometryTick() {
    const std::optional<Odometry> latest = odom_in.take();
    if (!latest) return;
    // A jump the velocity cannot explain: distrust odometry (hover) for a while.
    if (last_sample) {
      const TrajectorySample& before = *last_sample;
      if (odometryJumped(before.position, before.velocity_mps, before.t_s, latest->pose.position,
                         latest->velocity_mps, latest->stamp_s, config.odometry_jump_m)) {
        jump_hold_until_s = clock->now_s() + config.odometry_jump_hold_s;
        event("watchdog", "odometry jumped " +
                              std::to_string((latest->pose.position - before.position).norm()) + " m in " +
                              std::to_string(latest->stamp_s - before.t_s) + " s: hovering");
      }
    }
    pose.put(*latest);
    TrajectorySample s;
    s.t_s = latest->stamp_s;
    s.position = latest->pose.position;
    s.velocity_mps = latest->velocity_mps;
    s.yaw_rad = yawOf(latest->pose);
    last_sample = s;
    if (sink)
      sink->trajectory(s);
    else
      trajectory.push_back(s);
  }

  // ---------------------------------------------------------------- planner thread
  // One request: the planner round the movers' predictions, and the space-time stage first or
  // after it (motion.space_time, space_time.hpp).
  ReplanOutcome plan(const Job& job) {
    const std::string& mode = config.motion.space_time;
    const SpeedProfileLimits limits = speedProfileLimits(config.controller, config.motion);
    std::string timed_first;
    std::optional<ReplanOutcome> waiting;  // a timed plan too slow to take before the planner is asked
    if (job.space_time && mode == "first") {
      ReplanOutcome timed = spaceTimeReplan(replanner, *job.space_time, config.motion, limits, false);
      if (timed.solved && timed.retreat) {
        // Going back is the last resort: a way round first, briefly.
        timed_first = "space-time: " + timed.solved_by + " (no way round)";
        waiting = std::move(timed);
      } else if (timed.solved) {
        // How much later than at full speed it gets to the end (a plan that stops short: at the
        // least, going on at once when it ends).
        const SpeedProfile& p = *timed.profile;
        const double rest_s =
            p.reachesEnd() ? 0.0 : fastestTimeS(p.length() - p.samples().back().s_m, 0.0, limits);
        const double delay = p.endTime() - p.startTime() + rest_s -
                             fastestTimeS(p.length(), job.space_time->speed_mps, limits);
        if (delay <= config.motion.space_time_max_delay_s) return timed;
        timed_first = "space-time: the timed plan arrives " + std::to_string(delay) + " s late";
        waiting = std::move(timed);
      } else {
        timed_first = timed.message;
      }
    }
    ReplanRequest request = job.request;
    if (waiting)
      request.time_limit_s = waiting->retreat ? config.motion.space_time_retreat_detour_limit_s
                                              : config.motion.space_time_detour_limit_s;
    ReplanOutcome outcome = replanner(request, job.snapshot);
    if (outcome.solved && !timed_first.empty()) outcome.message = timed_first;  // why not timed
    if (!outcome.solved && waiting) {  // no way round: wait after all
      waiting->planner_time_s += outcome.planner_time_s;
      return std::move(*waiting);
    }
    if (outcome.solved || !job.space_time) return outcome;
    ReplanOutcome timed = spaceTimeReplan(replanner, *job.space_time, config.motion, limits, true);
    timed.planner_time_s += outcome.planner_time_s;
    if (timed.solved) return timed;
    outcome.message += (timed_first.empty() ? "" : "; " + timed_first) + "; " + timed.message;
    return outcome;
  }

  void plannerLoop() {
    while (true) {
      std::optional<Job> taken = plan_request.waitTake();
      if (!taken || stop) return;
      planNow(*taken);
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
        std::unique_lock<std::mutex> lock(timer_mutex);
        if (clock->waitUntil(timer_cv, lock, next, [&] { return stop.load(); })) return;
      }
      const double now = clock->now_s();
      next += period;
      if (next < now) next = now + period;
      commandTick(generator, now, last);
    }
  }

  // One velocity + yaw-rate command toward the estimator's target (or a hover).
  void commandTick(CommandGenerator& generator, double now, double& last) {
    const CommandTarget t = target.latest().value_or(CommandTarget{});
    const std::optional<Odometry> p = currentPose(now);
    CommandInput in;
    in.stamp_s = now;
    in.target = t.next;
    in.final_target = t.final_target;
    in.speed_limit_mps = t.speed_limit_mps;
    // Stale odometry or clouds: hover at once, whatever the estimator last said (it may be
    // one of its own periods behind).
    in.hold = t.hold || !p || now - p->stamp_s > config.odometry_timeout_s ||
              (map_ready && now - last_cloud_s > config.cloud_timeout_s);
    if (p) {
      in.position = p->pose.position;
      in.yaw_rad = yawOf(p->pose);
    }
    const VelocityCommand command = generator.compute(in, now - last);
    last = now;
    drone->sendVelocity(command);  // refused (false) unless Flying: nothing else to do then
    const CommandSample sample{now, command, state.load(), in.hold};
    if (sink)
      sink->command(sample);
    else
      commands.push_back(sample);
  }

  // ---------------------------------------------------------------- estimator thread
  void publishTarget(bool hold, const Vec3* p = nullptr, const ObstacleQuery* mapped = nullptr,
                     const Vec3& velocity = Vec3::Zero()) {
    CommandTarget t;
    if (p) {
      const ControllerConfig& c = config.controller;
      t.speed_limit_mps = estimator->speedLimit(
          *p, {c.max_speed_mps, c.max_accel_mps2, c.max_lateral_accel_mps2, c.turn_lead_s}, velocity);
    }
    t.next = estimator->next();
    // On a retreat the estimator's next point may already be on the way back (it is popped
    // delta_m early): the target leads the schedule along the way to the waiting place instead,
    // and comes to rest there with it.
    if (timed_plan && timed_retreat)
      t.next = timed_plan->pointAt(std::min(timed_plan->arcAt(clock->now_s()) + 1.0, timed_plan->length()));
    if (p && mapped && t.next && config.clearance_brake_mps2 > 0.0)
      t.speed_limit_mps = std::min(
          t.speed_limit_mps, brakingSpeedLimit(*p, *t.next, *mapped, config.estimator.body,
                                               config.fail_safe_distance_m, config.clearance_brake_mps2));
    if (p && timed_plan) t.speed_limit_mps = std::min(t.speed_limit_mps, timedSpeed(*p));
    t.final_target = estimator->nextIsFinal();
    t.hold = hold || !t.next;
    last_speed_limit_mps = t.hold ? 0.0 : t.speed_limit_mps;
    target.put(t);
  }

  // The vehicle is where its timed plan says, within kOnScheduleM along and across the path.
  bool onSchedule(const Vec3& p, double now) const {
    constexpr double kOnScheduleM = 0.5;
    if (!timed_plan) return false;
    double off = 0.0;
    const double s = timed_plan->project(p, &off);
    return off <= kOnScheduleM && std::abs(timed_plan->arcAt(now) - s) <= kOnScheduleM;
  }

  // The speed that keeps a timed plan's schedule: its speed now, plus a pull towards where it
  // says the vehicle should be (a vehicle ahead of it slows down, one behind it catches up).
  double timedSpeed(const Vec3& p) const {
    constexpr double kScheduleGainPerS = 1.0;
    const double now = clock->now_s();
    const double lead = timed_plan->arcAt(now) - timed_plan->project(p);
    return std::clamp(timed_plan->speedAt(now) + kScheduleGainPerS * lead, 0.0,
                      config.controller.max_speed_mps);
  }

  // The fail-safe escape (safety.hpp: chooseEscape with the vehicle's motion); none: hold.
  void publishEscape(const Vec3& p, const Vec3& velocity_mps, const ObstacleQueryPtr& snapshot,
                     const std::deque<Vec3>& flown) {
    EscapeMotion motion;
    motion.velocity_mps = velocity_mps;
    motion.speed_mps = config.escape_speed_mps;
    motion.max_speed_mps = config.controller.max_speed_mps;
    motion.accel_mps2 = config.controller.max_accel_mps2;
    motion.clear_m = escapeClearM(config);
    motion.fail_safe_m = config.fail_safe_distance_m;
    CommandTarget t;
    if (const auto step = chooseEscape(p, snapshot.get(), flown, config.estimator.body, motion)) {
      t.next = step->target;
      t.hold = false;
      t.speed_limit_mps = step->speed_mps;
    }
    target.put(t);
  }

  // The back-off after failed replans: 1 m steps back along the flown path at escape speed, or
  // one that at least ends further from the obstacles (safety.hpp: chooseEscape); else hold.
  void publishBackoff(const Vec3& p, const ObstacleQueryPtr& snapshot, const std::deque<Vec3>& flown) {
    CommandTarget t;
    if (const auto next = chooseEscape(p, snapshot.get(), flown, config.estimator.body)) {
      t.next = *next;
      t.hold = false;
      t.speed_limit_mps = config.escape_speed_mps;
    }
    target.put(t);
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
    target.put(t);
  }

  // The machine's decision, carried out: its events logged in order, its state published, the
  // end of the mission signalled.
  void apply(Decision& d, FsmMemory& memory) {
    for (const FsmEvent& e : d.events) event(e.type, e.detail);
    planner_failures += d.failures;
    memory = d.next;
    state = memory.state;
    if (d.finished) {
      std::lock_guard<std::mutex> lock(end_mutex);
      if (end_reason.empty()) end_reason = *d.finished;
      end_cv.notify_all();
    }
  }

  // What the drone displays (FlightViewer): the paths, the map near the vehicle, the movers.
  void showView(double now, const std::optional<Odometry>& odom, const ObstacleQueryPtr& snapshot,
                const std::vector<MovingObstacle>& tracked) {
    FlightView v;
    v.t_s = now;
    v.state = toString(state.load());
    if (!target_shown) {
      v.target = estimator->target();
      target_shown = true;
    }
    v.online.assign(estimator->online().begin(), estimator->online().end());
    v.projected = std::exchange(unshown_projected, std::nullopt);
    if (snapshot && odom) {
      v.map_points =
          snapshot->obstaclesWithin(odom->pose.position, config.estimator.obs_avoid_distance_m + 2.0);
      v.map_resolution_m = snapshot->resolution_m();
    }
    for (const MovingObstacle& m : tracked)
      v.movers.push_back({m.centerAt(now), m.velocity_mps, m.radius_m, m.z_min, m.z_max});
    viewer->show(v);
  }

  // The planner's answer to the request in flight, if it came: applied to the estimator (or
  // not), recorded, logged.
  // Checked first against the map as it is now (the plan was made on an older snapshot, by a
  // planner that may misbehave): finite, and free for the vehicle's true body.
  std::optional<ReplanAnswer> takeAnswer(double now, const std::optional<Odometry>& odom,
                                         const ObstacleQueryPtr& current) {
    std::optional<std::pair<std::uint64_t, ReplanOutcome>> result = plan_result.take();
    if (!result || !replans.isAnswer(result->first)) return std::nullopt;  // none, or a stale one
    TrajectoryEstimator& est = *estimator;
    ReplanOutcome& outcome = result->second;
    if (outcome.solved) {
      PathCheck check;
      // A timed plan may pass where a mover stands now: its points are masked (mover_mask.hpp).
      const ObstacleQueryPtr masked =
          outcome.profile && current
              ? maskMovers(current, movers.latest().value_or(std::vector<MovingObstacle>{}), now)
              : current;
      check.map = masked.get();
      check.body = config.estimator.body;
      if (const std::string defect = pathDefect(outcome.path, check); !defect.empty()) {
        outcome.solved = false;
        outcome.message = "plan rejected: its path " + defect + " in the current map";
        event("plan_rejected", "id " + std::to_string(result->first) + ": " + outcome.message);
      }
    }
    const Vec3 here = odom ? odom->pose.position : replans.inFlight()->start;
    ReplanAnswer answer;
    answer.applied = outcome.solved && est.applyReplan(result->first, outcome.path, here);
    if (!answer.applied) est.replanFailed(result->first);
    const ReplanRecord& record = replans.answered(outcome, answer.applied, now, WallClock::now());
    if (answer.applied && viewer) unshown_projected = outcome.path;
    if (answer.applied) {
      timed_plan = outcome.profile;  // a spatial plan ends any schedule
      timed_retreat = outcome.retreat;
      timed_replans += outcome.profile ? 1 : 0;
      retreat_replans += outcome.retreat ? 1 : 0;
    }
    if (answer.applied)
      event("replan",
            "id " + std::to_string(record.id) + ", " + std::to_string(outcome.path.size()) + " points" +
                (outcome.solved_by.empty() ? "" : ", by " + outcome.solved_by) + ", margin " +
                std::to_string(outcome.margin_m) + " m" + ", call " +
                std::to_string(1e3 * outcome.call_time_s) + " ms" +
                (outcome.message.empty() ? "" : "; " + outcome.message),
            record.latency_ms, record.planner_time_ms);
    else
      answer.failure = outcome.message;
    return answer;
  }

  // A new conflict: the request goes to the planner with the map it was found in.
  void postRequest(const EstimatorUpdate& update, const ObstacleQueryPtr& mapped,
                   const ObstacleQueryPtr& checked, std::vector<MovingObstacle> tracked, const Vec3& p,
                   const Vec3& velocity, double now, const std::deque<Vec3>& trail) {
    replans.posted(*update.request, WallClock::now());
    event("conflict", "obstacle " + std::to_string(update.conflict_distance_m) + " m ahead on T_online (" +
                          conflictCause(update, *mapped) + "); request " +
                          std::to_string(update.request->id));
    // The planner keeps plan_margin_m more from each mover than the check asks for: a path
    // grazing a prediction is in conflict again as soon as the mover moves on.
    ObstacleQueryPtr plan_snapshot = checked;
    std::optional<SpaceTimeInput> space_time;
    if (config.motion.enabled && mapped && !tracked.empty()) {
      if (config.motion.space_time != "off") {
        const Path3& target = update.request->target;
        const Vec3 along = target.size() >= 2 ? Vec3(target[1] - target[0]) : Vec3::Zero();
        space_time =
            SpaceTimeInput{*update.request,
                           maskMovers(mapped, tracked, now),
                           tracked,
                           now,
                           along.norm() > 1e-9 ? std::max(0.0, velocity.dot(along.normalized())) : 0.0,
                           config.estimator.body,
                           config.estimator.safety_margin_m};
        if (config.motion.space_time_retreat) {
          space_time->behind.push_back(p);
          for (auto it = trail.rbegin(); it != trail.rend(); ++it)
            if ((*it - p).norm() > 0.1) space_time->behind.push_back(*it);
          space_time->velocity_mps = velocity;
          space_time->brake_mps2 = config.controller.max_accel_mps2;
          space_time->known_m = config.estimator.obs_avoid_distance_m;
        }
      }
      plan_snapshot =
          predictMovers(mapped, std::move(tracked), p, now, config.motion, config.motion.plan_margin_m);
    }
    plan_request.put(Job{*update.request, plan_snapshot, std::move(space_time)});
  }

  // The estimator thread's own state between cycles.
  struct EstimatorWork {
    double period = 0.05;
    double start_s = 0.0;
    double next_progress = 0.0;
    FsmMemory memory;
    std::deque<Vec3> flown;  // recent positions, 0.25 m apart, for the escape direction
    std::deque<Vec3> trail;  // the way back for a space-time retreat (recordTrail)
    double last_clearance = std::numeric_limits<double>::infinity(), last_clearance_s = 0.0;
  };
  EstimatorWork estimatorWork() const {
    EstimatorWork work;
    work.period = 1.0 / config.estimator_rate_hz;
    work.start_s = work.next_progress = clock->now_s();
    work.memory.state = state.load();
    return work;
  }

  void estimatorLoop() {
    EstimatorWork loop = estimatorWork();
    double next = loop.start_s;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(est_mutex);
        clock->waitUntil(est_cv, lock, next, [&] { return stop.load() || result_posted; });
        if (stop) return;
        result_posted = false;
      }
      const double now = clock->now_s();
      if (now >= next) next += loop.period;
      if (next < now) next = now + loop.period;
      estimatorCycle(loop, now);
    }
  }

  // One cycle: gather what is known, let the state machine decide (state_machine.hpp), carry
  // out its command.
  void estimatorCycle(EstimatorWork& loop, double now) {
    TrajectoryEstimator& est = *estimator;
    // Timed to the end of the cycle (whichever `continue` ends it).
    struct CycleTimer {
      Impl& self;
      double t_s;
      WallClock::time_point start = WallClock::now();
      float cross_track_m = std::numeric_limits<float>::quiet_NaN();
      ~CycleTimer() {
        const CycleSample c{t_s, static_cast<float>(1e3 * wallSeconds(start, WallClock::now())),
                            cross_track_m};
        if (self.sink)
          self.sink->cycle(c);
        else
          self.cycles.push_back(c);
      }
    } timer{*this, now};

    CycleInputs in;
    in.now_s = now;
    in.mission_timed_out = now - loop.start_s > config.mission_timeout_s;
    const std::optional<Odometry> odom = currentPose(now);
    ObstacleQueryPtr snapshot = map_ready ? map->snapshot() : nullptr;
    if (loop.memory.state != ExecState::Done && loop.memory.state != ExecState::Failed &&
        !in.mission_timed_out)
      in.answer = takeAnswer(now, odom, snapshot);
    in.request_in_flight = replans.inFlight().has_value();
    in.has_odometry = odom.has_value();

    // The watchdog, and an obstacle closing in faster than the vehicle moves (a mover the
    // tracker missed): the fail-safe before contact.
    WatchdogInput w;
    w.now_s = now;
    w.last_odometry_s = odom ? odom->stamp_s : -1e300;
    w.last_cloud_s = last_cloud_s;
    w.replan_pending = in.request_in_flight;
    w.replan_wall_age_s = replans.inFlightAgeS(WallClock::now());
    w.jump_hold_until_s = jump_hold_until_s;
    if (odom && snapshot) w.clearance_m = snapshot->clearance(odom->pose.position, config.estimator.body);
    in.verdict = checkWatchdog(w, config);
    if (in.verdict == WatchdogVerdict::Ok && odom &&
        closingIn(loop.last_clearance, w.clearance_m, now - loop.last_clearance_s, odom->velocity_mps.norm(),
                  config.evade_time_to_contact_s)) {
      in.verdict = WatchdogVerdict::FailSafe;
      w.clearance_m = std::min(w.clearance_m, config.fail_safe_distance_m);  // also gates the exit
    }
    in.clearance_m = w.clearance_m;
    loop.last_clearance = odom && snapshot ? snapshot->clearance(odom->pose.position, config.estimator.body)
                                           : std::numeric_limits<double>::infinity();
    loop.last_clearance_s = now;

    // Movers: tracked by the cloud thread; the evasion check when it can judge.
    std::vector<MovingObstacle> tracked;
    if (config.motion.enabled && snapshot && odom && in.verdict != WatchdogVerdict::StaleOdometry) {
      tracked = movers.latest().value_or(std::vector<MovingObstacle>{});
      // Escape directions keep the safety margin from mapped obstacles, like planned paths.
      in.evasion = chooseEvasion(odom->pose.position, odom->velocity_mps, tracked, now, config.estimator.body,
                                 snapshot.get(), config.motion, config.estimator.safety_margin_m,
                                 onSchedule(odom->pose.position, now) ? timed_plan.get() : nullptr);
    }

    if (viewer && viewer->viewRateHz() > 0 && now >= next_view_s) {
      next_view_s = now + 1.0 / viewer->viewRateHz();
      showView(now, odom, snapshot, tracked);
    }

    Decision d = step(loop.memory, in, config);
    if (d.abandon_request) est.replanFailed(replans.abandon());  // its late answer will be ignored
    apply(d, loop.memory);
    // A schedule holds only while it is loop.flown: evading, hovering or escaping breaks it.
    if (loop.memory.state != ExecState::Following && loop.memory.state != ExecState::Replanning)
      timed_plan.reset();
    switch (d.command) {
      case Command::None:
        return;
      case Command::Hold:
        publishTarget(true);
        return;
      case Command::Evade:
        publishEvasion(odom->pose.position, in.evasion->direction);
        return;
      case Command::Escape:
        publishEscape(odom->pose.position, odom->velocity_mps, snapshot, loop.flown);
        return;
      case Command::Land:  // the mission has failed (apply() signalled its end)
        publishTarget(true);
        drone->land();
        return;
      case Command::Emergency:
        publishTarget(true);
        drone->emergencyStop();
        return;
      default:
        break;
    }
    const Vec3 p = odom->pose.position;
    if (loop.flown.empty() || (loop.flown.back() - p).norm() > 0.25) {
      loop.flown.push_back(p);
      if (loop.flown.size() > 40) loop.flown.pop_front();
    }
    if (config.motion.space_time_retreat) recordTrail(loop.trail, p);
    if (d.command == Command::Backoff) {
      publishBackoff(p, snapshot, loop.flown);
      return;
    }

    // The estimator sees the movers predicted along their velocity (the same snapshot the
    // planner gets, each mover plan_margin_m wider); no check while a retry waits.
    const ObstacleQueryPtr mapped = snapshot;
    // A retreat's schedule ends at its waiting place (the way back is then checked as any
    // T_online is, and replanned if a mover still blocks it); delta_m before it would turn the
    // vehicle back while it still moves towards the place.
    constexpr double kRetreatArrivedM = 0.25;
    if (timed_plan &&
        (now > timed_plan->endTime() ||
         timed_plan->project(p) >=
             timed_plan->length() - (timed_retreat ? kRetreatArrivedM : config.estimator.delta_m)))
      timed_plan.reset();  // its schedule is over: the usual arrival times again
    if (config.motion.enabled && snapshot)
      // Under a timed plan the movers' own points in the map are theirs, not static: the
      // schedule keeps clear of the movers (mover_mask.hpp).
      snapshot = predictMovers(timed_plan ? maskMovers(snapshot, tracked, now) : snapshot, tracked, p, now,
                               config.motion, 0.0, timed_plan);
    const ObstacleQuery* checked = d.may_request || est.replanPending() ? snapshot.get() : nullptr;
    // Space-time replanning can wait for a mover to leave the goal: the goal is then checked
    // against the static map alone (trajectory_estimator.hpp).
    ObstacleQueryPtr goal_map;
    if (checked && config.motion.enabled && config.motion.space_time != "off" && mapped)
      goal_map = maskMovers(mapped, tracked, now);
    const EstimatorUpdate update = est.update(p, checked, goal_map.get());
    if (checked && !update.conflict) replans.conflictGone();
    if (update.request && !update.done && update.error.empty())
      postRequest(update, mapped, snapshot, std::move(tracked), p, odom->velocity_mps, now, loop.trail);
    Decision after = afterEstimator(loop.memory, update, now, config);
    apply(after, loop.memory);
    if (after.command == Command::Hold) {
      publishTarget(true);
      return;
    }
    publishTarget(after.hold, &p, mapped.get(), odom->velocity_mps);
    if (timed_plan && last_speed_limit_mps < 0.05) waited_s += loop.period;
    if (loop.memory.state == ExecState::Following && !after.hold)
      timer.cross_track_m = static_cast<float>(est.crossTrackError(p, 2.0 * config.estimator.delta_m + 1.0));

    if (progress && now >= loop.next_progress) {
      loop.next_progress = now + 1.0;
      progress(Progress{now, est.distanceToGo(p), replans.applied(), loop.memory.state});
    }
  }

  // Ends the flight in `s` unless it has ended already.
  void endAs(ExecState s, const std::string& why) {
    if (state.load() != ExecState::Done && state.load() != ExecState::Failed) finish(s, why);
  }

  // Arms and takes off to the first waypoint's height (or takeoff_altitude_m); true when
  // airborne, in state Following. Otherwise the flight has failed, with the drone's refusal.
  bool takeOff(ExecutiveResult& result) {
    setState(ExecState::TakingOff, "");
    const double altitude =
        std::isnan(config.takeoff_altitude_m) ? estimator->target().front().z() : config.takeoff_altitude_m;
    if (!drone->arm() && drone->state() != PlatformState::Landed) {
      endAs(ExecState::Failed, std::string("arm refused in state ") + toString(drone->state()));
      return false;
    }
    if (!drone->takeOff(altitude)) {
      endAs(ExecState::Failed, std::string("take-off refused in state ") + toString(drone->state()));
      return false;
    }
    result.takeoff_s = clock->now_s();
    if (sink) sink->tookOff(result.takeoff_s);
    setState(ExecState::Following, "airborne");
    return true;
  }

  // The flight is over, however it ended: its end time recorded, every loop told to stop.
  void endFlight(ExecutiveResult& result) {
    endAs(ExecState::Failed, "stopped");
    result.end_s = clock->now_s();
    if (sink) sink->ended(result.end_s);
    requestStop();
  }

  ExecutiveResult run() {
    ExecutiveResult result;
    result.target = estimator->target();
    if (config.lock_step) {
      flyLockStep(result);
      return collect(std::move(result));
    }
    drone->setOdometryCallback([this](const Odometry& o) { odom_in.put(o); });
    drone->setCloudCallback(
        [this](const PointCloud& c, const Pose& p) { cloud_in.put(std::make_pair(c, p)); });
    drone->start();
    std::thread cloud_thread([this] { cloudLoop(); });
    std::thread odometry_thread;
    std::thread estimator_thread, planner_thread, command_thread;
    try {
      const bool have_odometry =
          odom_in.waitFilled(clock->wallTimeAt(clock->now_s() + config.first_odometry_timeout_s));
      if (!have_odometry) {
        endAs(ExecState::Failed, stop ? "stopped" : "no odometry from the drone");
      } else {
        odometry_thread = std::thread([this] { odometryLoop(); });
        if (takeOff(result)) {
          command_thread = std::thread([this] { commandLoop(); });
          planner_thread = std::thread([this] { plannerLoop(); });
          estimator_thread = std::thread([this] { estimatorLoop(); });
          std::unique_lock<std::mutex> lock(end_mutex);
          end_cv.wait(lock, [&] { return stop.load() || !end_reason.empty(); });
        }
      }
    } catch (const std::exception& e) {
      endAs(ExecState::Failed, e.what());
    }
    endFlight(result);
    for (std::thread* t :
         {&estimator_thread, &command_thread, &planner_thread, &odometry_thread, &cloud_thread})
      if (t->joinable()) t->join();
    return collect(std::move(result));
  }

  // ---------------------------------------------------------------- lock-step
  // One thread, the caller's, does everything in a fixed order on the drone's simulated clock,
  // so a seed gives the same flight byte for byte (the threads above race the clock instead):
  //   the drone simulates up to the next executive event (drone->advanceTo) and its callbacks
  //   run here at once: odometry becomes P_current, a scan goes into the map and the tracker;
  //   then, at that time, the estimator cycle, then the command. A replan request is planned
  //   right after the cycle that posted it, and its answer is taken by the next cycle: planning
  //   costs one estimator period of simulated time, whatever it costs in wall time, and the
  //   planners' time limits become iteration budgets (ReplannerConfig::iterations_per_s) so
  //   their answers do not depend on the machine either.
  bool ended() {
    std::lock_guard<std::mutex> lock(end_mutex);
    return stop.load() || !end_reason.empty();
  }

  void flyLockStep(ExecutiveResult& result) {
    CloudWork clouds_work = cloudWork();
    drone->setOdometryCallback([this](const Odometry& o) {
      odom_in.put(o);
      odometryTick();
    });
    drone->setCloudCallback([this, &clouds_work](const PointCloud& c, const Pose& p) {
      std::pair<PointCloud, Pose> item(c, p);
      processCloud(item, clouds_work);
    });
    try {
      drone->start();
      const double first_by = clock->now_s() + config.first_odometry_timeout_s;
      while (!pose.latest() && clock->now_s() < first_by && !stop) drone->advanceTo(clock->now_s() + 0.01);
      if (!pose.latest()) {
        endAs(ExecState::Failed, stop ? "stopped" : "no odometry from the drone");
      } else if (takeOff(result)) {  // the drone steps itself through the climb
        EstimatorWork loop = estimatorWork();
        CommandGenerator generator(config.controller);
        const double command_period = 1.0 / config.controller.command_rate_hz;
        double next_cycle = loop.start_s, next_command = loop.start_s, last_command = loop.start_s;
        while (!ended()) {
          const double t = std::min(next_cycle, next_command);
          drone->advanceTo(t);
          if (t >= next_cycle) {
            estimatorCycle(loop, t);
            next_cycle += loop.period;
            if (std::optional<Job> job = plan_request.take()) planNow(*job);
          }
          if (t >= next_command) {
            commandTick(generator, t, last_command);
            next_command += command_period;
          }
        }
      }
    } catch (const std::exception& e) {
      endAs(ExecState::Failed, e.what());
    }
    endFlight(result);
    // The landing steps the drone too: nothing of this flight's is fed from here on (no other
    // thread calls the drone's callbacks in lock-step, so they may change now).
    drone->setCloudCallback(nullptr);
    drone->setOdometryCallback(nullptr);
  }

  // The planner's work on one job, its answer posted for the next estimator cycle.
  void planNow(const Job& job) {
    ReplanOutcome outcome;
    const WallClock::time_point call_start = WallClock::now();
    try {
      outcome = plan(job);
    } catch (const std::exception& e) {
      outcome = ReplanOutcome{};
      outcome.message = e.what();
    }
    outcome.call_time_s = wallSeconds(call_start, WallClock::now());  // planning + smoothing + checks
    plan_result.put(std::make_pair(job.request.id, std::move(outcome)));
  }

  // Hands the vehicle back and gathers the flight's logs (every thread has ended).
  ExecutiveResult collect(ExecutiveResult result) {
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
    result.cycles = std::move(cycles);
    result.replans = replans.takeRecords();
    result.clouds = clouds;
    result.cloud_to_map_ms = cloud_to_map_ms.get();
    result.planner_failures = planner_failures;
    result.timed_replans = timed_replans;
    result.retreat_replans = retreat_replans;
    result.waited_s = waited_s;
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
void Executive::setRecordSink(std::shared_ptr<FlightRecordSink> sink) {
  impl_->sink = std::move(sink);
  if (impl_->sink) impl_->replans.keepPathsOfLast(FlightRecordSink::kKeptReplanPaths);
}
void Executive::setMoverObserver(std::function<void(const std::vector<MovingObstacle>&)> observer) {
  impl_->mover_observer = std::move(observer);
}
void Executive::setProgressCallback(std::function<void(const Progress&)> callback) {
  impl_->progress = std::move(callback);
}
ExecState Executive::state() const { return impl_->state.load(); }

}  // namespace mavplan::executive
