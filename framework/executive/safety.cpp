#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/safety.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mavplan::executive {

const char* toString(WatchdogVerdict verdict) {
  switch (verdict) {
    case WatchdogVerdict::Ok:
      return "ok";
    case WatchdogVerdict::StaleOdometry:
      return "stale_odometry";
    case WatchdogVerdict::StaleClouds:
      return "stale_clouds";
    case WatchdogVerdict::PlannerTimeout:
      return "planner_timeout";
    case WatchdogVerdict::FailSafe:
      return "fail_safe";
    case WatchdogVerdict::OdometryJump:
      return "odometry_jump";
  }
  return "unknown";
}

WatchdogVerdict checkWatchdog(const WatchdogInput& in, const ExecutiveConfig& config) {
  if (in.clearance_m < config.fail_safe_distance_m) return WatchdogVerdict::FailSafe;
  if (in.now_s - in.last_odometry_s > config.odometry_timeout_s) return WatchdogVerdict::StaleOdometry;
  if (in.now_s < in.jump_hold_until_s) return WatchdogVerdict::OdometryJump;
  if (in.now_s - in.last_cloud_s > config.cloud_timeout_s) return WatchdogVerdict::StaleClouds;
  if (in.replan_pending && in.replan_wall_age_s > config.planner_timeout_s)
    return WatchdogVerdict::PlannerTimeout;
  return WatchdogVerdict::Ok;
}

bool odometryJumped(const Vec3& before_p, const Vec3& before_v, double before_s, const Vec3& after_p,
                    const Vec3& after_v, double after_s, double limit_m) {
  if (!(limit_m > 0.0)) return false;
  const double dt = after_s - before_s;
  if (!(dt > 0.0) || dt > 2.0) return false;  // out of order, or too long apart to judge
  const Vec3 expected = before_p + 0.5 * (before_v + after_v) * dt;
  return (after_p - expected).norm() > limit_m;
}

double brakingSpeedLimit(const Vec3& p, const Vec3& next, const ObstacleQuery& mapped, const RobotBody& body,
                         double fail_safe_distance_m, double brake_mps2) {
  const auto nearest = mapped.nearestObstacle(p);
  const Vec3 heading = next - p;
  if (!(brake_mps2 > 0.0) || !nearest || heading.norm() < 1e-6 || (nearest->point - p).norm() < 1e-6)
    return std::numeric_limits<double>::infinity();
  // The commanded heading only. Capping by the vehicle's own velocity as well (it lags its
  // commands in turns) slows it beside movers' mapped points too, in their way: the one sweep
  // that tried it had movers hit 2 of its first 3 flights (docs/fly/README.md).
  const double toward = heading.normalized().dot((nearest->point - p).normalized());
  if (toward <= 0.0) return std::numeric_limits<double>::infinity();
  const double room = std::max(0.0, mapped.clearance(p, body) - fail_safe_distance_m);
  // The floor lets a vehicle at the fail-safe distance still creep along its path.
  return std::max(0.2, std::sqrt(2.0 * brake_mps2 * room) / toward);
}

std::optional<Vec3> escapeTarget(const Vec3& p, const ObstacleQuery* mapped, const std::deque<Vec3>& flown) {
  Vec3 dir = Vec3::Zero();
  for (auto it = flown.rbegin(); it != flown.rend(); ++it)
    if ((*it - p).norm() >= 1.0) {
      dir = (*it - p).normalized();
      break;
    }
  const auto nearest = mapped ? mapped->nearestObstacle(p) : std::nullopt;
  if (nearest && (p - nearest->point).norm() > 1e-6) dir += 0.5 * (p - nearest->point).normalized();
  if (dir.norm() <= 1e-6) return std::nullopt;
  return Vec3(p + dir.normalized());
}

namespace {
// The speed an escape along unit `dir` is flown at (EscapeMotion).
double escapeSpeed(const EscapeMotion& motion, const Vec3& dir) {
  const double own = motion.velocity_mps.allFinite() ? motion.velocity_mps.dot(dir) : 0.0;
  return std::min(std::max(motion.speed_mps, own), std::max(motion.speed_mps, motion.max_speed_mps));
}

// The vehicle's state in simulation, and the clearance where last sampled.
struct Flight {
  Vec3 q = Vec3::Zero(), v = Vec3::Zero(), sampled = Vec3::Zero();
  double t = 0.0;
};
constexpr double kStepS = 0.05;  // simulation step; the map is sampled every second one

// One step toward velocity `goal_v` at the acceleration limit (`answer` false: the lag, the
// velocity held).
void step(Flight& f, const Vec3& goal_v, bool answer, double accel_mps2) {
  Vec3 dv = answer ? Vec3(goal_v - f.v) : Vec3::Zero();
  if (dv.norm() > accel_mps2 * kStepS) dv *= accel_mps2 * kStepS / dv.norm();
  f.q += (f.v + 0.5 * dv) * kStepS;
  f.v += dv;
  f.t += kStepS;
}

// The clearance at f.q, checking the segment flown since the last sample (negative: touched).
double sample(Flight& f, const ObstacleQuery& mapped, const RobotBody& body) {
  if (!mapped.isSegmentFree(f.sampled, f.q, body)) return -1.0;
  f.sampled = f.q;
  return mapped.clearance(f.q, body);
}

// The escape along `dir` flown on from `start` (the end of the response lag, shared by every
// direction): when the vehicle first has clear_m (sampled every 0.1 s), or infinity when it
// does not get there before `give_up_s`, or comes below `floor` on the way, or once clear
// cannot brake to a stop (the lag again first) keeping fail_safe_m.
double clearAfterS(const Flight& start, const Vec3& dir, const ObstacleQuery& mapped, const RobotBody& body,
                   const EscapeMotion& motion, double floor, double horizon_s, double give_up_s) {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  const Vec3 wanted = dir * escapeSpeed(motion, dir);
  Flight f = start;
  double clear_after = kNever;
  for (int i = 1; f.t < horizon_s - 1e-9; ++i) {
    const bool braking = f.t > clear_after + motion.response_lag_s - 1e-9;
    step(f, braking ? Vec3::Zero() : wanted, !std::isfinite(clear_after) || braking, motion.accel_mps2);
    const bool stopped = braking && f.v.norm() <= 1e-9;
    if (i % 2 && !stopped) continue;
    const double c = sample(f, mapped, body);
    if (std::isfinite(clear_after)) {
      if (c < std::min(motion.fail_safe_m, motion.clear_m)) return kNever;
      if (stopped) return clear_after;
    } else {
      if (c < floor || c < 0.0) return kNever;
      if (c >= motion.clear_m)
        clear_after = f.t;
      else if (f.t > give_up_s)
        return kNever;  // a sooner way is already known
    }
  }
  return kNever;  // not clear, or not stopped, within the horizon
}

// The soonest way clear (EscapeMotion), or none.
std::optional<EscapeStep> soonestClear(const Vec3& p, const ObstacleQuery& mapped,
                                       const std::optional<Vec3>& hint, const RobotBody& body,
                                       const EscapeMotion& motion, double here) {
  // The lag first: the same for every direction. If the vehicle touches during it, or is
  // already clear at its end, there is nothing to choose between here.
  Flight lagged;
  lagged.q = lagged.sampled = p;
  lagged.v = motion.velocity_mps;
  double at_lag_end = here;
  for (int i = 1; lagged.t < motion.response_lag_s - 1e-9; ++i) {
    step(lagged, Vec3::Zero(), false, motion.accel_mps2);
    if (i % 2) continue;
    at_lag_end = sample(lagged, mapped, body);
    if (at_lag_end < 0.0) return std::nullopt;
  }
  if (lagged.t > 0.0) at_lag_end = sample(lagged, mapped, body);
  if (at_lag_end < 0.0 || at_lag_end >= motion.clear_m) return std::nullopt;
  // Never more than 0.1 m closer than where the vehicle is when it starts to answer.
  const double floor = std::max(0.0, std::min(at_lag_end, motion.clear_m) - 0.1);
  // Long enough to clear and to stop from the top speed, with the lag twice.
  const double horizon_s = std::max(
      motion.horizon_s, 2.0 * motion.response_lag_s + 2.0 + motion.max_speed_mps / motion.accel_mps2);

  const Vec3 preferred = hint ? Vec3((*hint - p).normalized()) : Vec3::Zero();
  std::vector<Vec3> dirs;
  if (motion.velocity_mps.head<2>().norm() > 1e-6)  // first: on along the vehicle's motion
    dirs.push_back(Vec3(motion.velocity_mps.x(), motion.velocity_mps.y(), 0.0).normalized());
  if (hint) dirs.push_back(preferred);
  for (int e = 0; e <= 1; ++e)
    for (int k = 0; k < (e == 0 ? 16 : 8); ++k) {
      const double az = k * 2.0 * M_PI / (e == 0 ? 16 : 8), el = e * M_PI / 4.0;
      dirs.push_back(Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
    }
  struct Way {
    Vec3 dir;
    double clear_after_s, change_mps;
  };
  std::vector<Way> ways;
  double soonest = std::numeric_limits<double>::infinity();
  for (const Vec3& dir : dirs) {
    const double after = clearAfterS(lagged, dir, mapped, body, motion, floor, horizon_s, soonest + 0.1);
    if (!std::isfinite(after)) continue;
    ways.push_back({dir, after, (dir * escapeSpeed(motion, dir) - lagged.v).norm()});
    soonest = std::min(soonest, after);
  }
  // Among the ways about as soon: those needing about the least change of velocity (a vehicle
  // already going a way out keeps going, rather than switching between ways its momentum makes
  // equal), and of those the nearest escapeTarget's direction.
  double least_change = std::numeric_limits<double>::infinity();
  for (const Way& w : ways)
    if (w.clear_after_s <= soonest + 0.1 + 1e-9) least_change = std::min(least_change, w.change_mps);
  const Way* best = nullptr;
  for (const Way& w : ways)
    if (w.clear_after_s <= soonest + 0.1 + 1e-9 &&
        w.change_mps <= least_change + 0.25 * motion.speed_mps + 1e-9 &&
        (!best || w.dir.dot(preferred) > best->dir.dot(preferred)))
      best = &w;
  if (!best) return std::nullopt;
  return EscapeStep{p + best->dir, escapeSpeed(motion, best->dir)};
}
}  // namespace

std::optional<EscapeStep> chooseEscape(const Vec3& p, const ObstacleQuery* mapped,
                                       const std::deque<Vec3>& flown, const RobotBody& body,
                                       const EscapeMotion& motion) {
  if (mapped && p.allFinite() && motion.velocity_mps.allFinite()) {
    const double here = mapped->clearance(p, body);
    if (here > 0.0 && here < motion.clear_m)
      if (auto soonest = soonestClear(p, *mapped, escapeTarget(p, mapped, flown), body, motion, here))
        return soonest;
  }
  if (const auto step = chooseEscape(p, mapped, flown, body)) return EscapeStep{*step, motion.speed_mps};
  return std::nullopt;
}

std::optional<Vec3> chooseEscape(const Vec3& p, const ObstacleQuery* mapped, const std::deque<Vec3>& flown,
                                 const RobotBody& body) {
  const std::optional<Vec3> first = escapeTarget(p, mapped, flown);
  if (!mapped) return first;
  const double here = mapped->clearance(p, body);
  auto acceptable = [&](const Vec3& q) {
    return q.allFinite() && (mapped->isSegmentFree(p, q, body) || mapped->clearance(q, body) > here + 0.05);
  };
  if (first && acceptable(*first)) return first;
  std::optional<Vec3> best;
  double best_clearance = -std::numeric_limits<double>::infinity();
  for (int e = 0; e <= 1; ++e)
    for (int k = 0; k < (e == 0 ? 16 : 8); ++k) {
      const double az = k * 2.0 * M_PI / (e == 0 ? 16 : 8), el = e * M_PI / 4.0;
      const Vec3 q = p + Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      if (!acceptable(q)) continue;
      const double c = mapped->clearance(q, body);
      if (c > best_clearance) {
        best_clearance = c;
        best = q;
      }
    }
  return best;
}

double escapeClearM(const ExecutiveConfig& config) { return 1.5 * config.fail_safe_distance_m + 0.1; }

bool closingIn(double last_clearance_m, double clearance_m, double dt_s, double own_speed_mps,
               double time_to_contact_s) {
  if (!(dt_s > 0.0) || !std::isfinite(last_clearance_m) || !std::isfinite(clearance_m) ||
      !(time_to_contact_s > 0.0))
    return false;
  // What the vehicle's own motion cannot explain.
  const double closing = (last_clearance_m - clearance_m) / dt_s - own_speed_mps;
  return closing > 0.3 && clearance_m < closing * time_to_contact_s;
}

}  // namespace mavplan::executive
