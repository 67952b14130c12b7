// mavplan::SimDrone.
//
// Threads and locking protocol
// ----------------------------
// Two kinds of threads touch a SimDrone: the one sim thread (started by start(), joined by
// stop()) and callers of the public API (the executive's threads, a test).
//
// `mutex_` guards everything both sides use: the platform mode of the sim (`mode`, take-off
// target), the last velocity command and when it arrived, the vehicle state, the collision
// monitor, the moving-obstacle tracks, and the `stop_requested` / `running` flags. The sim
// thread holds it while it steps the physics (a few microseconds per step) and never while it
// ray casts or runs a callback, so a callback may call sendVelocity() or groundTruth().
//
// The sim thread alone owns the Lidar (the Embree scene) and the odometry noise generator.
//
// The sim thread sleeps on `wake_` through Clock::waitUntil until the next event on the sim
// schedule (physics step, odometry, scan) or until stop() sets `stop_requested`: no busy
// waiting. onTakeOff()/onLand() sleep on `done_` until the sim thread reports the manoeuvre
// finished (or an emergency or stop() ends it). Events missed because the wall clock ran ahead
// (a slow scan at a high real-time factor) are skipped, never queued: the physics catches up
// in fixed steps, odometry and scans resume at the next slot.
//
// Lock-step (`lock_step: true`): no sim thread. The clock is a ManualClock; advanceTo(t), called
// by the executive's one lock-step thread, runs every event up to t at its own time and invokes
// the callbacks in that thread; take-off and landing step the simulation themselves.
#include "faults.hpp"
#include "gaussian.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/sim/ground_truth.hpp>
#include <mavplan/sim/sim_drone.hpp>
#include <mavplan/thinned_track.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>

namespace mavplan::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTakeOffTolerance_m = 0.05;  // within this of the altitude, and
constexpr double kSettledSpeed_mps = 0.1;     // slower than this: take-off is done

enum class Mode { Landed, TakingOff, Flying, Landing, Emergency };

// Next slot of a periodic schedule strictly after `now` (missed slots are skipped).
double nextSlot(double slot, double period, double now) {
  if (slot > now) return slot;
  return slot + period * (std::floor((now - slot) / period) + 1.0);
}

}  // namespace

struct SimDrone::Impl {
  SimDroneConfig config;
  World world;
  std::unique_ptr<Lidar> lidar;  // sim thread only (after construction)
  // After the lidar, so the scene build (up to a second for a big forest in a sanitizer build)
  // does not pass as simulated time.
  // A ScaledClock, or in lock-step (config.lock_step) `manual`: the simulated time advanceTo()
  // has reached, with no sim thread.
  std::shared_ptr<ManualClock> manual;
  std::shared_ptr<Clock> clock;
  Gaussian odometry_noise;  // sim thread only
  FaultInjector faults;     // guarded by `mutex` (the sim thread and sendVelocity use it)

  mutable std::mutex mutex;
  std::condition_variable wake;  // the sim thread waits on it
  std::condition_variable done;  // onTakeOff / onLand wait on it
  bool stop_requested = false;
  bool running = false;
  bool started = false;
  Mode mode = Mode::Landed;
  double target_altitude_m = 0.0;
  VelocityCommand command;
  double command_received_s = -1e300;
  Vehicle vehicle;
  CollisionMonitor monitor;
  double t_phys_s = 0.0;
  std::vector<ThinnedTrack<Vec3>> tracks;  // bounded however long the flight
  std::thread thread;

  Impl(const SimDroneConfig& c, World w)
      : config(c),
        world(std::move(w)),
        lidar(c.lidar_enabled ? std::make_unique<Lidar>(world, c.lidar, c.seed ^ 0x6C69646172ULL) : nullptr),
        manual(c.lock_step ? std::make_shared<ManualClock>() : nullptr),
        clock(manual ? std::shared_ptr<Clock>(manual) : std::make_shared<ScaledClock>(c.real_time_factor)),
        odometry_noise(c.seed ^ 0x6F646F6D65747279ULL),
        faults(c.faults, c.seed ^ 0x6661756C74ULL),
        vehicle(c.vehicle, initialState(c)),
        monitor(world, c.body_radius_m),
        tracks(world.moving_obstacles.size()) {
    if (!(c.physics_rate_hz > 0 && c.odometry_rate_hz > 0 && c.lidar_rate_hz > 0 && c.track_interval_s > 0))
      throw std::invalid_argument("SimDrone: rates and track_interval_s must be > 0");
    if (!(c.body_radius_m > 0 && c.command_timeout_s > 0 && c.takeoff_speed_mps > 0 && c.land_speed_mps > 0))
      throw std::invalid_argument("SimDrone: body radius, command timeout and climb speeds must be > 0");
  }

  static VehicleState initialState(const SimDroneConfig& c) {
    VehicleState s;
    s.position = c.start_position;
    s.yaw_rad = c.start_yaw_rad;
    return s;
  }

  bool airborne(Mode m) const { return m == Mode::TakingOff || m == Mode::Flying || m == Mode::Landing; }

  // One physics step at t_phys_s -> t_phys_s + dt. Caller holds `mutex`.
  void stepLocked(double dt) {
    const double ground_z = config.start_position.z();
    const VehicleState& s = vehicle.state();
    const double t = t_phys_s + dt;
    Vec3 v_cmd = Vec3::Zero();
    double yaw_cmd = 0.0;
    bool move = true;
    switch (mode) {
      case Mode::Landed:
        move = false;
        break;
      case Mode::TakingOff:
        // A proportional climb capped at the take-off speed: slows down onto the altitude.
        v_cmd.z() = std::clamp(2.0 * (target_altitude_m - s.position.z()), -config.takeoff_speed_mps,
                               config.takeoff_speed_mps);
        break;
      case Mode::Flying:
        // Like a real autopilot's offboard timeout: no fresh command, brake to a hover.
        if (t - command_received_s <= config.command_timeout_s) {
          v_cmd = command.velocity_mps;
          yaw_cmd = command.yaw_rate_rps;
        }
        break;
      case Mode::Landing:
        v_cmd.z() = -std::clamp(2.0 * (s.position.z() - ground_z), 0.2, config.land_speed_mps);
        break;
      case Mode::Emergency:
        // Hover where it is (or stay on the ground if it never left it).
        move = s.position.z() > ground_z + 1e-6 || s.velocity_mps.norm() > 0.0;
        break;
    }
    if (move) vehicle.step(dt, v_cmd, yaw_cmd);
    t_phys_s = t;
    const VehicleState& n = vehicle.state();

    if (mode == Mode::TakingOff && std::abs(target_altitude_m - n.position.z()) < kTakeOffTolerance_m &&
        n.velocity_mps.norm() < kSettledSpeed_mps) {
      mode = Mode::Flying;
      faults.airborne(t);
      command = VelocityCommand{};
      command_received_s = t;  // hover from here until the first command
      done.notify_all();
    } else if (mode == Mode::Landing && n.position.z() <= ground_z + 1e-3) {
      VehicleState on_ground = n;
      on_ground.position.z() = ground_z;
      on_ground.velocity_mps.setZero();
      on_ground.yaw_rate_rps = 0.0;
      vehicle.setState(on_ground);
      mode = Mode::Landed;
      done.notify_all();
    }
    // Ground truth while off the ground; the ground itself only counts in free flight (take-off
    // and landing touch it by design).
    const bool flying_free = mode == Mode::Flying || (mode == Mode::Emergency && move);
    if (airborne(mode) || flying_free) monitor.update(vehicle.state().position, t, flying_free);
  }

  // The sim schedule (sim thread, or the lock-step caller).
  double next_odom = 0.0, next_scan = 0.0, next_track = 0.0;

  void beginSchedule() {
    std::lock_guard<std::mutex> lock(mutex);
    t_phys_s = clock->now_s();
    next_odom = next_scan = next_track = t_phys_s;
  }
  // The next event on the schedule. Caller holds `mutex`.
  double nextEventLocked() const {
    return std::min(
        {t_phys_s + 1.0 / config.physics_rate_hz, next_odom, config.lidar_enabled ? next_scan : 1e300});
  }

  // Everything due by `now`: the physics caught up in fixed steps, the tracks, messages the
  // fault injector held back, odometry and the scan. Caller does not hold `mutex`.
  void runDue(double now) {
    const double dt = 1.0 / config.physics_rate_hz;
    const double odom_period = 1.0 / config.odometry_rate_hz, scan_period = 1.0 / config.lidar_rate_hz;
    VehicleState state;
    double stamp;
    std::vector<Odometry> due_odometry;
    std::vector<std::pair<PointCloud, Pose>> due_clouds;
    {
      std::lock_guard<std::mutex> lock(mutex);
      while (t_phys_s + dt <= now) stepLocked(dt);
      if (next_track <= t_phys_s) {
        for (std::size_t i = 0; i < world.moving_obstacles.size(); ++i)
          tracks[i].add(motionPosition(world.moving_obstacles[i].motion, t_phys_s));
        next_track = nextSlot(next_track, config.track_interval_s, t_phys_s);
      }
      state = vehicle.state();
      stamp = t_phys_s;
      due_odometry = faults.dueOdometry(stamp);
      due_clouds = faults.dueClouds(stamp);
    }
    // Messages the fault injector held back (delays), now due; with no fault, each is due at
    // once and published in the same iteration it was made.
    for (const Odometry& o : due_odometry) publishOdometry(o);
    for (const auto& [cloud, sensor] : due_clouds) publishCloud(cloud, sensor);
    const double at = stamp;
    if (next_odom <= at) {
      Odometry odom;
      odom.stamp_s = stamp;
      odom.pose = state.pose();
      for (int i = 0; i < 3; ++i) {
        odom.pose.position[i] += odometry_noise.next(config.odometry_position_noise_m);
        odom.velocity_mps[i] =
            state.velocity_mps[i] + odometry_noise.next(config.odometry_velocity_noise_mps);
      }
      odom.yaw_rate_rps = state.yaw_rate_rps;
      std::vector<Odometry> now_due;
      {
        std::lock_guard<std::mutex> lock(mutex);
        faults.odometry(odom, stamp);
        now_due = faults.dueOdometry(stamp);
      }
      for (const Odometry& o : now_due) publishOdometry(o);
      next_odom = nextSlot(next_odom, odom_period, at);
    }
    if (lidar && next_scan <= at) {
      lidar->setTime(stamp);
      const Pose body = state.pose();
      Pose sensor;
      sensor.position = body.position + body.orientation * config.lidar_offset.position;
      sensor.orientation = body.orientation * config.lidar_offset.orientation;
      PointCloud scan = lidar->scan(sensor, stamp);
      std::vector<std::pair<PointCloud, Pose>> now_due;
      {
        std::lock_guard<std::mutex> lock(mutex);
        faults.cloud(std::move(scan), sensor, stamp);
        now_due = faults.dueClouds(stamp);
      }
      for (const auto& [cloud, pose] : now_due) publishCloud(cloud, pose);
      next_scan = nextSlot(next_scan, scan_period, at);
    }
  }

  // The sim thread: sleeps until the next event, then runs what is due by the clock.
  void run() {
    beginSchedule();
    while (true) {
      {
        std::unique_lock<std::mutex> lock(mutex);
        if (clock->waitUntil(wake, lock, nextEventLocked(), [this] { return stop_requested; })) break;
      }
      runDue(clock->now_s());
    }
  }

  // Lock-step: every physics step up to t_s, with the odometry and scans due at each (they are
  // stamped with the physics time, so a step is the only event that can make one due), in the
  // caller's thread.
  void advanceTo(double t_s) {
    while (true) {
      double t_next;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!running || stop_requested) return;
        t_next = t_phys_s + 1.0 / config.physics_rate_hz;
      }
      if (t_next > t_s) break;
      manual->set(t_next);
      runDue(t_next);
    }
    manual->set(std::max(manual->now_s(), t_s));
  }

  // Lock-step take-off and landing: the simulation steps until the manoeuvre is over (a
  // simulated minute at most: a climb that long is a fault, and the mission fails on it).
  void stepWhile(Mode m) {
    const double limit = manual->now_s() + 60.0, dt = 1.0 / config.physics_rate_hz;
    while (manual->now_s() < limit) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (mode != m || stop_requested || !running) return;
      }
      advanceTo(manual->now_s() + dt);
    }
  }

  // Set by SimDrone's constructor: the base class's publish functions.
  std::function<void(const Odometry&)> publishOdometry;
  std::function<void(const PointCloud&, const Pose&)> publishCloud;
};

SimDrone::SimDrone(const SimDroneConfig& config, World world)
    : impl_(std::make_unique<Impl>(config, std::move(world))) {
  impl_->publishOdometry = [this](const Odometry& o) { DroneInterface::publishOdometry(o); };
  impl_->publishCloud = [this](const PointCloud& c, const Pose& p) { DroneInterface::publishCloud(c, p); };
}

SimDrone::SimDrone(const ParamValues& params)
    : SimDrone(simDroneConfigFromParams(params),
               params.getString("world_file").empty()
                   ? World{}
                   : loadWorldFile(params.getString("world_file"), std::uint64_t(params.getInt("seed")))) {}

SimDrone::~SimDrone() { stop(); }

ClockPtr SimDrone::clock() const { return impl_->clock; }
bool SimDrone::lockStepCapable() const { return impl_->manual != nullptr; }
void SimDrone::advanceTo(double t_s) {
  if (impl_->manual) impl_->advanceTo(t_s);
}

SensingLimits SimDrone::sensingLimits() const {
  const SimDroneConfig& c = impl_->config;
  SensingLimits s;
  s.range_m = c.lidar_enabled ? c.lidar.max_range_m : 0.0;
  s.scan_rate_hz = c.lidar_rate_hz;
  s.response_lag_s = c.vehicle.time_constant_s;
  s.max_decel_mps2 = c.vehicle.max_accel_mps2;
  return s;
}

void SimDrone::start() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->started) return;
  impl_->started = true;
  impl_->running = true;
  Impl* d = impl_.get();
  if (impl_->manual) {  // lock-step: the caller advances the simulation
    impl_->t_phys_s = impl_->clock->now_s();
    impl_->next_odom = impl_->next_scan = impl_->next_track = impl_->t_phys_s;
    return;
  }
  impl_->thread = std::thread([d] {
    try {
      d->run();
    } catch (const std::exception& e) {
      std::cerr << "SimDrone: simulation stopped: " << e.what() << "\n";
    }
    std::lock_guard<std::mutex> lock(d->mutex);
    d->running = false;
    d->done.notify_all();
  });
}

void SimDrone::stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->started) return;  // nothing to stop; start() still works
    impl_->stop_requested = true;
    impl_->wake.notify_all();
    impl_->done.notify_all();
  }
  if (impl_->thread.joinable()) impl_->thread.join();
}

GroundTruth SimDrone::groundTruth() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->monitor.truth();
}

WorldSketch SimDrone::worldSketch() const {
  WorldSketch sketch;
  const World& w = impl_->world;
  sketch.bounds = w.bounds;
  sketch.static_obstacles = w.static_obstacles;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (const MovingObstacle& m : w.moving_obstacles) sketch.moving_obstacles.push_back(m.at(impl_->t_phys_s));
  for (const ThinnedTrack<Vec3>& t : impl_->tracks) sketch.moving_tracks.push_back(t.items());
  return sketch;
}

std::vector<Vec3> SimDrone::moverCentersAt(double t_s) const {
  std::vector<Vec3> centers;  // the world is immutable after construction: no lock
  for (const MovingObstacle& m : impl_->world.moving_obstacles)
    centers.push_back(motionPosition(m.motion, t_s));
  return centers;
}

VehicleState SimDrone::trueState() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->vehicle.state();
}

const World& SimDrone::world() const { return impl_->world; }
const SimDroneConfig& SimDrone::config() const { return impl_->config; }

bool SimDrone::onArm() { return true; }
bool SimDrone::onDisarm() { return true; }

bool SimDrone::onTakeOff(double altitude_m) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  Impl& d = *impl_;
  if (!d.running || d.stop_requested || d.mode != Mode::Landed) return false;
  if (!std::isfinite(altitude_m) || altitude_m <= d.config.start_position.z() + kTakeOffTolerance_m)
    return false;
  // Above the world's ceiling the climb would never end in anything the world holds (a take-off
  // to 9999 m held the mission for hours): refused, the vehicle stays landed.
  if (altitude_m > d.world.bounds.max.z()) return false;
  d.mode = Mode::TakingOff;
  d.target_altitude_m = altitude_m;
  if (d.manual) {
    lock.unlock();
    d.stepWhile(Mode::TakingOff);
    lock.lock();
    return d.mode == Mode::Flying;
  }
  d.wake.notify_all();
  d.done.wait(lock, [&] { return d.mode != Mode::TakingOff || d.stop_requested || !d.running; });
  return d.mode == Mode::Flying;
}

bool SimDrone::onLand() {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  Impl& d = *impl_;
  if (!d.running || d.stop_requested || d.mode != Mode::Flying) return false;
  d.mode = Mode::Landing;
  if (d.manual) {
    lock.unlock();
    d.stepWhile(Mode::Landing);
    lock.lock();
    return d.mode == Mode::Landed;
  }
  d.wake.notify_all();
  d.done.wait(lock, [&] { return d.mode != Mode::Landing || d.stop_requested || !d.running; });
  return d.mode == Mode::Landed;
}

void SimDrone::onEmergencyStop() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->mode = Mode::Emergency;
  impl_->done.notify_all();
}

bool SimDrone::onSendVelocity(const VelocityCommand& command) {
  if (!command.velocity_mps.allFinite() || !std::isfinite(command.yaw_rate_rps)) return false;
  std::lock_guard<std::mutex> lock(impl_->mutex);
  // Ignored once landing or an emergency has begun (see drone.cpp).
  if (impl_->mode != Mode::Flying) return false;
  // A lost command (fault injection): sent, never received; the vehicle's own timeout brakes it.
  if (!impl_->faults.commandArrives(impl_->clock->now_s())) return true;
  impl_->command = command;
  impl_->command_received_s = impl_->clock->now_s();
  return true;
}

}  // namespace mavplan::sim
