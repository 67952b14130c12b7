#pragma once
// Space-time replanning by path-velocity decomposition (Kant & Zucker): the spatial path stays,
// and a speed profile along it keeps the vehicle clear of every mover's predicted position —
// slowing down, waiting at a safe place, or passing behind a mover — within the vehicle's speed
// and acceleration limits. Pure logic, no threads.
//
// The search: time in steps of dt, speed in steps of a·dt (a = max_accel_mps2), so that with
// constant acceleration over each step the arc length moves in exact multiples of a·dt²/2 and
// the (step, arc length, speed) lattice is searched breadth first without rounding drift. A
// lattice state is blocked when the point of the path at that arc length comes within
// mover radius + body radius + margin_m of the stretch the mover sweeps over the same window
// the conflict check uses (predicted_obstacles.hpp: early/late slack growing with the time
// ahead), so a profile the search accepts is not flagged by the timed conflict check.
// Beyond prediction_horizon_s nothing is predicted; the search then holds each mover where it
// is predicted at the horizon (the conservative choice for a plan that waits: it never counts
// on a mover leaving after the last moment it is predicted).
// The answer is the earliest arrival at the path's end; when none exists within max_time_s,
// the furthest safe place along the path where the vehicle stands still at max_time_s (a wait
// that the next conflict check revisits as the predictions move on).
#include <mavplan/executive/motion_tracker.hpp>

#include <optional>
#include <string>
#include <vector>

namespace mavplan::executive {

struct SpeedProfileLimits {
  double max_speed_mps = 1.5;
  double max_accel_mps2 = 1.0;
  double step_s = 0.2;       // nominal time step (rounded so that max_speed is a whole number of a·dt)
  double margin_m = 0.6;     // kept between the body's and every predicted mover's surface
  double max_time_s = 10.0;  // the search's span from the start
  double cell_m = 0.1;       // arc-length cells the blocked test is cached on
};

struct ProfileSample {
  double t_s = 0.0;  // clock time
  double s_m = 0.0;  // arc length along the path
  double v_mps = 0.0;
};

// A path with its schedule: the arc length and speed at every clock time, piecewise constant
// acceleration between samples.
class SpeedProfile {
 public:
  SpeedProfile(Path3 path, std::vector<ProfileSample> samples);

  const Path3& path() const { return path_; }
  const std::vector<ProfileSample>& samples() const { return samples_; }
  double length() const { return cumulative_.back(); }
  double startTime() const { return samples_.front().t_s; }
  double endTime() const { return samples_.back().t_s; }
  // The schedule reaches the end of the path (false: it ends standing still before it).
  bool reachesEnd() const { return samples_.back().s_m >= length() - 1e-6; }

  double arcAt(double t_s) const;    // scheduled arc length (clamped to the schedule's span)
  double speedAt(double t_s) const;  // scheduled speed (0 past the end of a schedule that waits)
  Vec3 pointAt(double s_m) const;
  // Arc length of the path point nearest p (horizontally and vertically), and that distance.
  double project(const Vec3& p, double* distance_m = nullptr) const;
  // First time the schedule is at arc length s, and the last (+inf where the schedule ends
  // standing at s; -inf/+inf for an s it never reaches: enterTime is +inf then).
  double enterTime(double s_m) const;
  double leaveTime(double s_m) const;
  // Time spent standing still (below 0.05 m/s) in the schedule.
  double plannedWaitS() const;

 private:
  Path3 path_;
  std::vector<double> cumulative_;  // arc length at each path point
  std::vector<ProfileSample> samples_;
};

// The shortest time to fly length_m from start_speed_mps within the limits (no movers): the
// baseline a timed plan's delay is measured against.
double fastestTimeS(double length_m, double start_speed_mps, const SpeedProfileLimits& limits);

// The profile along `path` (its first point is the vehicle's position at now_s, moving along it
// at start_speed_mps) that keeps clear of `movers` as predicted from now_s, or nullopt with the
// reason in *why (the start itself is blocked for every choice of speed, or no safe place to
// stand exists along the path).
std::optional<SpeedProfile> planSpeedProfile(const Path3& path, const std::vector<MovingObstacle>& movers,
                                             double now_s, double start_speed_mps, double body_radius_m,
                                             const MotionConfig& motion, const SpeedProfileLimits& limits,
                                             std::string* why = nullptr);

// The same search along a path that must end at rest: the vehicle comes to a stop at the path's
// end and stands there to max_time_s (the end is never passed, or entered moving), or, when it
// cannot get there or stay there, at the furthest safe place before it (nullopt: none, or the
// start is blocked). The space-time stage's retreat (space_time.hpp) goes back to a place of
// this kind to wait.
std::optional<SpeedProfile> planStopProfile(const Path3& path, const std::vector<MovingObstacle>& movers,
                                            double now_s, double start_speed_mps, double body_radius_m,
                                            const MotionConfig& motion, const SpeedProfileLimits& limits,
                                            std::string* why = nullptr);

}  // namespace mavplan::executive
