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

double escapeSpeed(const EscapeMotion& motion, const Vec3& dir) {
  return std::max(motion.speed_mps, motion.velocity_mps.dot(dir));
}

namespace {
// The vehicle flying escape direction `dir` as the controller does (see EscapeMotion): the time
// it first has clear_m of clearance (infinity: not within the horizon), and the least clearance
// on the way there, sampled every 0.1 s.
struct FlownEscape {
  double clear_after_s = std::numeric_limits<double>::infinity();
  double least_m = std::numeric_limits<double>::infinity();
};
FlownEscape flyEscape(const Vec3& p, const Vec3& dir, const ObstacleQuery& mapped, const RobotBody& body,
                      const EscapeMotion& motion) {
  FlownEscape out;
  constexpr double kDt = 0.05;
  const Vec3 wanted = dir * escapeSpeed(motion, dir);
  Vec3 q = p, v = motion.velocity_mps;
  for (int i = 1; i * kDt <= motion.horizon_s + 1e-9; ++i) {
    Vec3 dv = wanted - v;
    if (dv.norm() > motion.accel_mps2 * kDt) dv *= motion.accel_mps2 * kDt / dv.norm();
    q += (v + 0.5 * dv) * kDt;
    v += dv;
    if (i % 2) continue;
    const double c = mapped.clearance(q, body);
    out.least_m = std::min(out.least_m, c);
    if (c >= motion.clear_m) {
      out.clear_after_s = i * kDt;
      break;
    }
  }
  return out;
}

// The soonest way clear (EscapeMotion), or none.
std::optional<Vec3> soonestClear(const Vec3& p, const ObstacleQuery& mapped, const std::optional<Vec3>& hint,
                                 const RobotBody& body, const EscapeMotion& motion, double here) {
  const Vec3 preferred = hint ? Vec3((*hint - p).normalized()) : Vec3::Zero();
  const double floor = std::max(0.0, std::min(here, motion.clear_m) - 0.1);
  struct Way {
    Vec3 dir;
    double clear_after_s;
  };
  std::vector<Way> ways;
  auto consider = [&](const Vec3& dir) {
    const FlownEscape f = flyEscape(p, dir, mapped, body, motion);
    if (std::isfinite(f.clear_after_s) && f.least_m >= floor && f.least_m > 0.0)
      ways.push_back({dir, f.clear_after_s});
  };
  if (hint) consider(preferred);
  for (int e = 0; e <= 1; ++e)
    for (int k = 0; k < (e == 0 ? 16 : 8); ++k) {
      const double az = k * 2.0 * M_PI / (e == 0 ? 16 : 8), el = e * M_PI / 4.0;
      consider(Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
    }
  if (ways.empty()) return std::nullopt;
  double soonest = std::numeric_limits<double>::infinity();
  for (const Way& w : ways) soonest = std::min(soonest, w.clear_after_s);
  const Way* best = nullptr;
  for (const Way& w : ways)
    if (w.clear_after_s <= soonest + 0.1 + 1e-9 && (!best || w.dir.dot(preferred) > best->dir.dot(preferred)))
      best = &w;
  return Vec3(p + best->dir);
}
}  // namespace

std::optional<Vec3> chooseEscape(const Vec3& p, const ObstacleQuery* mapped, const std::deque<Vec3>& flown,
                                 const RobotBody& body, const EscapeMotion* motion) {
  const std::optional<Vec3> first = escapeTarget(p, mapped, flown);
  if (!mapped) return first;
  const double here = mapped->clearance(p, body);
  if (motion && here < motion->clear_m && p.allFinite() && motion->velocity_mps.allFinite())
    if (auto soonest = soonestClear(p, *mapped, first, body, *motion, here)) return soonest;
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
