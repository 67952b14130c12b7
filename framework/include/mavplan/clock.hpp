#pragma once
// Time for the replanning executive and the vehicle. A real vehicle runs on the wall clock; the
// simulator runs on a clock that advances `real_time_factor` times faster than the wall clock
// (`mavplan fly --speed K`). Every thread of the executive reads time and waits through one
// Clock, so a mission flies the same in simulated seconds at any speed, and waits are ordinary
// condition-variable waits on the equivalent wall-clock instant: no thread ever busy-waits.
//
// Why a scaled wall clock and not a lock-step simulated clock: planner computation is real work
// that must cost simulated time (the vehicle hovers while a replan is in flight). At speed K a
// planner that takes t wall seconds costs K*t simulated seconds, so results at K > 1 are
// pessimistic, never optimistic. Latencies that measure computation (planner time, replan
// latency) are reported in wall time by the executive.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>

namespace mavplan {

class Clock {
 public:
  using WallTime = std::chrono::steady_clock::time_point;
  virtual ~Clock() = default;

  // Seconds on this clock.
  virtual double now_s() const = 0;

  // The steady_clock instant at which this clock will read `t_s`.
  virtual WallTime wallTimeAt(double t_s) const = 0;

  // How many clock seconds pass per wall second (1 for real time).
  virtual double realTimeFactor() const = 0;

  // Waits on `cv` (with `lock` held) until the clock reads `t_s` or `stop()` is true; returns
  // stop(). Spurious wake-ups are handled.
  template <class Predicate>
  bool waitUntil(std::condition_variable& cv, std::unique_lock<std::mutex>& lock, double t_s,
                 Predicate stop) const {
    return cv.wait_until(lock, wallTimeAt(t_s), stop);
  }
};

using ClockPtr = std::shared_ptr<const Clock>;

// Reads `start_s + factor * (wall time since construction)`. factor 1 is the wall clock.
class ScaledClock final : public Clock {
 public:
  explicit ScaledClock(double real_time_factor = 1.0, double start_s = 0.0);
  double now_s() const override;
  WallTime wallTimeAt(double t_s) const override;
  double realTimeFactor() const override { return factor_; }

 private:
  double factor_;
  double start_s_;
  WallTime origin_;
};

// A clock that reads what it was last set to: the simulated time of a lock-step flight
// (Executive with lock_step, a drone that steps its simulation in advanceTo()). Nothing waits on
// it: wallTimeAt() is "now", so a stray wait returns at once instead of hanging. Set from one
// thread, read from any.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(double start_s = 0.0) : now_(start_s) {}
  double now_s() const override { return now_.load(); }
  WallTime wallTimeAt(double) const override { return std::chrono::steady_clock::now(); }
  double realTimeFactor() const override { return 1.0; }
  void set(double t_s) { now_.store(t_s); }

 private:
  std::atomic<double> now_;
};

}  // namespace mavplan
