// Evading a mover closing in on the vehicle (see chooseEvasion in safety.hpp).
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/safety.hpp>
#include <mavplan/executive/speed_profile.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavplan::executive {

namespace {
// Smallest body-to-mover gap over [0, horizon] with the vehicle moving at constant `velocity`
// (climbing or descending with it too: a vehicle coming down onto a mover's top is a threat),
// or where `schedule` puts it.
double minGap(const Vec3& p, const Vec3& velocity, const MovingObstacle& m, double now_s, double body_r,
              double horizon_s, double* at_s = nullptr, const SpeedProfile* schedule = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  for (double t = 0.0; t <= horizon_s + 1e-9; t += 0.1) {
    const Vec3 q = schedule ? schedule->pointAt(schedule->arcAt(now_s + t)) : Vec3(p + velocity * t);
    if (q.z() < m.z_min - body_r || q.z() > m.z_max + body_r) continue;
    const double gap = horizontalNorm(q - m.centerAt(now_s + t)) - m.radius_m - body_r;
    if (gap < best) {
      best = gap;
      if (at_s) *at_s = t;
    }
  }
  return best;
}
// The same for a vehicle that accelerates at accel_mps2 from `velocity` toward `target_velocity`
// (horizontal) and then holds it.
double minGapAccelerating(const Vec3& p, const Vec3& velocity, const Vec3& target_velocity, double accel_mps2,
                          const MovingObstacle& m, double now_s, double body_r, double horizon_s) {
  double best = std::numeric_limits<double>::infinity();
  if (p.z() < m.z_min - body_r || p.z() > m.z_max + body_r) return best;
  const double dt = 0.05;
  Vec3 q = p, v = velocity;
  for (double t = 0.0; t <= horizon_s + 1e-9; t += dt) {
    best = std::min(best, horizontalNorm(q - m.centerAt(now_s + t)) - m.radius_m - body_r);
    Vec3 dv = target_velocity - v;
    if (dv.norm() > accel_mps2 * dt) dv *= accel_mps2 * dt / dv.norm();
    q += (v + 0.5 * dv) * dt;
    v += dv;
  }
  return best;
}
}  // namespace

EvasionDecision chooseEvasion(const Vec3& p, const Vec3& velocity_mps,
                              const std::vector<MovingObstacle>& movers, double now_s, const RobotBody& body,
                              const ObstacleQuery* map, const MotionConfig& config, double map_margin_m,
                              const SpeedProfile* schedule) {
  EvasionDecision d;
  const RobotBody map_body = inflated(body, map_margin_m);  // static obstacles keep the planned margin
  const double r = body.boundingRadius();
  double worst = std::numeric_limits<double>::infinity();
  for (const MovingObstacle& m : movers) {
    double at = 0.0;
    const double gap = minGap(p, velocity_mps, m, now_s, r, config.evade_horizon_s, &at, schedule);
    // Closest now and not touching: the gap only grows from here, fleeing gains nothing (it
    // made a vehicle beside a passing mover flip between evading and following for seconds).
    if (at <= 0.0 && gap > 0.0) continue;
    if (gap < worst) {
      worst = gap;
      d.mover_id = m.id;
      d.time_to_closest_s = at;
    }
  }
  d.predicted_gap_m = worst;
  if (!(worst < config.evade_distance_m)) return d;
  d.evade = true;
  // 16 horizontal directions, free in the map for 1 s of escape. Any keeping at least
  // 2 x evade_distance_m from every mover over the horizon is safe; among those, the most
  // perpendicular to the threatening mover's velocity (out of its line of motion rather than
  // racing ahead of it); if none is safe, the one keeping the most room.
  const double safe_gap = 2.0 * config.evade_distance_m + 0.1;
  Vec3 threat_dir = Vec3::Zero();
  for (const MovingObstacle& m : movers)
    if (m.id == d.mover_id && horizontalNorm(m.velocity_mps) > 1e-9)
      threat_dir = horizontal(m.velocity_mps).normalized();
  // Picks among the 16 directions whose first second of escape the map leaves free for body
  // `b`, those scoring above `floor` (the smallest gap to any mover on the way); true when one
  // was chosen.
  auto pick = [&](const RobotBody& b, double floor) {
    double best_capped = -std::numeric_limits<double>::infinity(), best_perp = -1.0, best_raw = best_capped;
    bool found = false;
    for (int k = 0; k < 16; ++k) {
      const double a = k * M_PI / 8.0;
      const Vec3 dir(std::cos(a), std::sin(a), 0.0);
      // From a little way out: the mover's own points (in the map, beside the body) must not
      // veto every direction.
      if (map && !map->isSegmentFree(p + dir * 0.4, p + dir * std::max(0.5, config.evade_speed_mps), b))
        continue;
      double score = std::numeric_limits<double>::infinity();
      for (const MovingObstacle& m : movers)
        score =
            std::min(score, minGapAccelerating(p, horizontal(velocity_mps), dir * config.evade_speed_mps,
                                               config.evade_accel_mps2, m, now_s, r, config.evade_horizon_s));
      if (!(score > floor)) continue;
      const double capped = std::min(score, safe_gap);
      const double perp = std::abs(dir.x() * threat_dir.y() - dir.y() * threat_dir.x());
      const bool better = capped > best_capped + 1e-6 ||
                          (capped > best_capped - 1e-6 &&
                           (perp > best_perp + 1e-6 || (perp > best_perp - 1e-6 && score > best_raw + 1e-6)));
      if (better) {
        best_capped = capped;
        best_perp = perp;
        best_raw = score;
        d.direction = dir;
        found = true;
      }
    }
    return found;
  };
  if (pick(map_body, -std::numeric_limits<double>::infinity()) || !map) return d;
  // Every way out is blocked for the body with its margin. Holding would leave the vehicle in
  // the mover's way (a real-time campaign flight held beside a passing mover and was grazed), so
  // before that: the plain body (the margin is for planned paths; this is one second of escape),
  // in a direction that keeps more room from the movers than braking to a hover would.
  double hold = std::numeric_limits<double>::infinity();
  for (const MovingObstacle& m : movers)
    hold = std::min(hold, minGapAccelerating(p, horizontal(velocity_mps), Vec3::Zero(),
                                             config.evade_accel_mps2, m, now_s, r, config.evade_horizon_s));
  // "More room" by at least kMinGain_m: scores are sampled every 0.05 s, so two ways into the
  // same contact can differ by up to a twentieth of a second of closing speed.
  constexpr double kMinGain_m = 0.2;
  if (pick(body, hold + kMinGain_m)) {
    d.plain_body = true;
    return d;
  }
  return d;  // direction stays zero when every direction is blocked: the caller holds
}

}  // namespace mavplan::executive
