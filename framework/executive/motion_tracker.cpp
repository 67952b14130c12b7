// Moving-obstacle detection, tracking, prediction and evasion (see motion_tracker.hpp).
#include <mavplan/executive/motion_tracker.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace mavplan::executive {

namespace {
void requirePositive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0))
    throw std::invalid_argument(std::string("motion: ") + name + " must be a positive number, got " +
                                std::to_string(v));
}
Vec3 flat(const Vec3& v) { return Vec3(v.x(), v.y(), 0.0); }
double flatNorm(const Vec3& v) { return std::hypot(v.x(), v.y()); }
}  // namespace

void MotionConfig::validate() const {
  requirePositive(voxel_m, "voxel_m");
  requirePositive(max_range_m, "max_range_m");
  requirePositive(max_cluster_extent_m, "max_cluster_extent_m");
  requirePositive(association_gate_m, "association_gate_m");
  requirePositive(velocity_window_s, "velocity_window_s");
  requirePositive(min_track_span_s, "min_track_span_s");
  requirePositive(min_speed_mps, "min_speed_mps");
  requirePositive(max_speed_mps, "max_speed_mps");
  requirePositive(track_timeout_s, "track_timeout_s");
  requirePositive(prediction_horizon_s, "prediction_horizon_s");
  requirePositive(planning_speed_mps, "planning_speed_mps");
  requirePositive(evade_horizon_s, "evade_horizon_s");
  requirePositive(evade_speed_mps, "evade_speed_mps");
  requirePositive(evade_accel_mps2, "evade_accel_mps2");
  if (!(std::isfinite(min_height_m))) throw std::invalid_argument("motion: min_height_m must be finite");
  if (!(std::isfinite(inflation_m) && inflation_m >= 0.0))
    throw std::invalid_argument("motion: inflation_m must be >= 0");
  if (!(std::isfinite(plan_margin_m) && plan_margin_m >= 0.0))
    throw std::invalid_argument("motion: plan_margin_m must be >= 0");
  if (!(std::isfinite(early_slack_s) && early_slack_s >= 0.0))
    throw std::invalid_argument("motion: early_slack_s must be >= 0");
  if (!(std::isfinite(late_slack_s) && late_slack_s >= 0.0))
    throw std::invalid_argument("motion: late_slack_s must be >= 0");
  // 1 or more: a point's blocked window would reach back to "now" however far out it is.
  if (!(std::isfinite(slack_growth) && slack_growth >= 0.0 && slack_growth < 1.0))
    throw std::invalid_argument("motion: slack_growth must be in [0, 1)");
  if (!(std::isfinite(evade_distance_m) && evade_distance_m >= 0.0))
    throw std::invalid_argument("motion: evade_distance_m must be >= 0");
  if (min_cluster_points < 1) throw std::invalid_argument("motion: min_cluster_points must be >= 1");
  if (!(std::isfinite(fov_up_deg) && std::isfinite(fov_down_deg) && fov_down_deg < fov_up_deg &&
        fov_up_deg <= 90.0 && fov_down_deg >= -90.0))
    throw std::invalid_argument("motion: need -90 <= fov_down_deg < fov_up_deg <= 90");
  if (!(std::isfinite(fov_edge_deg) && fov_edge_deg >= 0.0))
    throw std::invalid_argument("motion: fov_edge_deg must be >= 0");
  if (min_track_span_s > velocity_window_s)
    throw std::invalid_argument("motion: min_track_span_s must not exceed velocity_window_s");
  if (min_speed_mps >= max_speed_mps)
    throw std::invalid_argument("motion: min_speed_mps must be below max_speed_mps");
}

// ------------------------------------------------------------------ clustering
std::vector<Cluster> clusterPoints(const std::vector<Eigen::Vector3f>& points, const Vec3& sensor,
                                   const MotionConfig& config) {
  // Voxel key: 21 bits per axis (offset so negative cells pack), enough for +-300 km at 0.3 m.
  auto key = [](long x, long y, long z) {
    const long o = 1L << 20;
    return (static_cast<std::uint64_t>(x + o) << 42) | (static_cast<std::uint64_t>(y + o) << 21) |
           static_cast<std::uint64_t>(z + o);
  };
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells;
  const double inv = 1.0 / config.voxel_m;
  for (const Eigen::Vector3f& pf : points) {
    if (!pf.allFinite()) continue;
    const Vec3 p = pf.cast<double>();
    if (p.z() < config.min_height_m || (p - sensor).norm() > config.max_range_m) continue;
    cells[key(std::lround(std::floor(p.x() * inv)), std::lround(std::floor(p.y() * inv)),
              std::lround(std::floor(p.z() * inv)))]
        .push_back(p);
  }
  std::vector<Cluster> out;
  std::unordered_map<std::uint64_t, bool> seen;
  seen.reserve(cells.size());
  for (const auto& [k0, unused] : cells) {
    (void)unused;
    if (seen[k0]) continue;
    seen[k0] = true;
    std::vector<std::uint64_t> stack{k0}, members;
    while (!stack.empty()) {
      const std::uint64_t k = stack.back();
      stack.pop_back();
      members.push_back(k);
      const long mask = (1L << 21) - 1, o = 1L << 20;
      const long x = static_cast<long>(k >> 42) - o, y = static_cast<long>((k >> 21) & mask) - o,
                 z = static_cast<long>(k & mask) - o;
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dz = -1; dz <= 1; ++dz) {
            const std::uint64_t n = key(x + dx, y + dy, z + dz);
            if (cells.count(n) && !seen[n]) {
              seen[n] = true;
              stack.push_back(n);
            }
          }
    }
    Cluster c;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::uint64_t k : members)
      for (const Vec3& p : cells.at(k)) {
        c.centroid += p;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        ++c.points;
      }
    if (static_cast<int>(c.points) < config.min_cluster_points) continue;
    if (std::max(hi.x() - lo.x(), hi.y() - lo.y()) > config.max_cluster_extent_m) continue;
    c.centroid /= static_cast<double>(c.points);
    for (std::uint64_t k : members)
      for (const Vec3& p : cells.at(k)) c.radius_m = std::max(c.radius_m, flatNorm(p - c.centroid));
    c.z_min = lo.z();
    c.z_max = hi.z();
    double elev_min = 90.0, elev_max = -90.0;  // degrees, seen from the sensor
    for (std::uint64_t k : members)
      for (const Vec3& p : cells.at(k)) {
        const double e = std::atan2(p.z() - sensor.z(), flatNorm(p - sensor)) * 180.0 / M_PI;
        elev_min = std::min(elev_min, e);
        elev_max = std::max(elev_max, e);
      }
    if (elev_max >= config.fov_up_deg - config.fov_edge_deg)
      c.z_max = std::numeric_limits<double>::infinity();
    if (elev_min <= config.fov_down_deg + config.fov_edge_deg)
      c.z_min = -std::numeric_limits<double>::infinity();
    out.push_back(c);
  }
  return out;
}

// ------------------------------------------------------------------ tracking
MotionTracker::MotionTracker(MotionConfig config) : config_(std::move(config)) { config_.validate(); }

void MotionTracker::fitVelocity(Track& track) const {
  track.velocity_valid = false;
  if (track.history.size() < 3) return;
  const double span = track.history.back().first - track.history.front().first;
  if (span < config_.min_track_span_s) return;
  double t_mean = 0.0;
  Vec3 c_mean = Vec3::Zero();
  for (const auto& [t, c] : track.history) {
    t_mean += t;
    c_mean += flat(c.centroid);
  }
  t_mean /= track.history.size();
  c_mean /= static_cast<double>(track.history.size());
  double stt = 0.0;
  Vec3 stc = Vec3::Zero();
  for (const auto& [t, c] : track.history) {
    stt += (t - t_mean) * (t - t_mean);
    stc += (t - t_mean) * (flat(c.centroid) - c_mean);
  }
  if (stt <= 0.0) return;
  track.velocity = stc / stt;  // horizontal only: the visible height of a trunk changes with range
  track.velocity_valid = true;
}

void MotionTracker::update(const PointCloud& scan, const Vec3& sensor) {
  const double t = scan.stamp_s;
  const std::vector<Cluster> clusters = clusterPoints(scan.points, sensor, config_);
  // Greedy nearest association against each track's predicted centroid.
  struct Pair {
    double d;
    std::size_t track, cluster;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const auto& [t_last, c_last] = tracks_[i].history.back();
    const Vec3 predicted =
        flat(c_last.centroid) +
        (tracks_[i].velocity_valid ? Vec3(tracks_[i].velocity * (t - t_last)) : Vec3::Zero());
    for (std::size_t j = 0; j < clusters.size(); ++j) {
      const double d = flatNorm(flat(clusters[j].centroid) - predicted);
      if (d < config_.association_gate_m) pairs.push_back({d, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<bool> track_used(tracks_.size(), false), cluster_used(clusters.size(), false);
  for (const Pair& p : pairs) {
    if (track_used[p.track] || cluster_used[p.cluster]) continue;
    track_used[p.track] = cluster_used[p.cluster] = true;
    Track& tr = tracks_[p.track];
    tr.history.emplace_back(t, clusters[p.cluster]);
    while (tr.history.size() > 2 && t - tr.history.front().first > config_.velocity_window_s)
      tr.history.pop_front();
    fitVelocity(tr);
  }
  for (std::size_t j = 0; j < clusters.size(); ++j)
    if (!cluster_used[j]) {
      Track tr;
      tr.id = next_id_++;
      tr.history.emplace_back(t, clusters[j]);
      tracks_.push_back(std::move(tr));
    }
  tracks_.erase(
      std::remove_if(tracks_.begin(), tracks_.end(),
                     [&](const Track& tr) { return t - tr.history.back().first > config_.track_timeout_s; }),
      tracks_.end());
}

std::vector<MovingObstacle> MotionTracker::movers() const {
  std::vector<MovingObstacle> out;
  for (const Track& tr : tracks_) {
    if (!tr.velocity_valid) continue;
    const double speed = flatNorm(tr.velocity);
    if (speed < config_.min_speed_mps || speed > config_.max_speed_mps) continue;
    MovingObstacle m;
    m.id = tr.id;
    m.stamp_s = tr.history.back().first;
    m.center = tr.history.back().second.centroid;
    m.velocity_mps = tr.velocity;
    m.z_min = std::numeric_limits<double>::infinity();
    m.z_max = -m.z_min;
    for (const auto& [t, c] : tr.history) {  // the visible face changes scan to scan: take the widest
      m.radius_m = std::max(m.radius_m, c.radius_m);
      m.z_min = std::min(m.z_min, c.z_min);
      m.z_max = std::max(m.z_max, c.z_max);
    }
    // The lidar sees one face and a few rings of it: widen it, and heighten it as much (a
    // vehicle planned to pass just over the crate's seen top came down onto it).
    m.radius_m += config_.inflation_m;
    m.z_min -= config_.inflation_m;
    m.z_max += config_.inflation_m;
    out.push_back(m);
  }
  return out;
}

// ------------------------------------------------------------------ geometry
double distanceToSegment2d(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Eigen::Vector2d pp(p.x(), p.y()), aa(a.x(), a.y()), ab(b.x() - a.x(), b.y() - a.y());
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((pp - aa).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (pp - (aa + s * ab)).norm();
}

double segmentDistance2d(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const Eigen::Vector2d p(a0.x(), a0.y()), r(a1.x() - a0.x(), a1.y() - a0.y()), q(b0.x(), b0.y()),
      s(b1.x() - b0.x(), b1.y() - b0.y());
  const double den = cross(r, s);
  if (std::abs(den) > 1e-12) {  // proper crossing -> 0
    const double t = cross(q - p, s) / den, u = cross(q - p, r) / den;
    if (t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0) return 0.0;
  }
  return std::min({distanceToSegment2d(a0, b0, b1), distanceToSegment2d(a1, b0, b1),
                   distanceToSegment2d(b0, a0, a1), distanceToSegment2d(b1, a0, a1)});
}

// ------------------------------------------------------------------ prediction
namespace {
class PredictedQuery final : public ObstacleQuery {
 public:
  PredictedQuery(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, const Vec3& origin, double now_s,
                 const MotionConfig& c, double extra_margin_m)
      : base_(std::move(base)),
        movers_(std::move(movers)),
        origin_(origin),
        now_(now_s),
        config_(c),
        extra_margin_m_(extra_margin_m) {}

  bool isFree(const Vec3& p, const RobotBody& body) const override {
    return base_->isFree(p, body) && moverGap(p, body.boundingRadius()) > 0.0;
  }
  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const override {
    if (!base_->isSegmentFree(a, b, body)) return false;
    const double r = body.boundingRadius();
    for (const MovingObstacle& m : movers_) {
      if (std::max(a.z(), b.z()) < m.z_min - r || std::min(a.z(), b.z()) > m.z_max + r) continue;
      // The whole segment against the mover's sweep over every time the segment could be
      // flown: free there is free. Otherwise time it piece by piece (each piece against the
      // stretch the mover sweeps while the vehicle could be on that piece).
      // (The whole-segment test takes the full extra margin so it never passes a piece that the
      // piece test, with its ramped margin, would block.)
      if (!pieceHits(m, a, b, r + extra_margin_m_)) continue;
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kPieceM)));
      for (int i = 0; i < pieces; ++i) {
        const Vec3 p0 = a + (b - a) * (double(i) / pieces), p1 = a + (b - a) * (double(i + 1) / pieces);
        if (pieceHits(m, p0, p1, r + extraMargin(distanceToSegment2d(origin_, p0, p1)))) return false;
      }
    }
    return true;
  }
  double clearance(const Vec3& p, const RobotBody& body) const override {
    return std::min(base_->clearance(p, body), moverGap(p, body.boundingRadius()));
  }
  std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const override {
    std::optional<NearestObstacle> best = base_->nearestObstacle(p);
    for (const MovingObstacle& m : movers_) {
      const auto point = closestMoverPoint(m, p);
      if (!point) continue;
      const double d = (*point - p).norm();
      if (!best || d < best->distance_m) best = NearestObstacle{*point, d};
    }
    return best;
  }
  std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const override {
    std::vector<Vec3> out = base_->obstaclesWithin(center, radius_m);
    for (const MovingObstacle& m : movers_) {
      const auto point = closestMoverPoint(m, center);
      if (point && (*point - center).norm() <= radius_m) out.push_back(*point);
    }
    return out;
  }
  double resolution_m() const override { return base_->resolution_m(); }

 private:
  // Pieces a segment is timed in: at 1.5 m/s a piece takes ~0.17 s, well inside the slack.
  static constexpr double kPieceM = 0.25;
  // The piece a-b comes (horizontally) within m's radius + reach_m of where m is while the
  // vehicle could be on the piece.
  bool pieceHits(const MovingObstacle& m, const Vec3& a, const Vec3& b, double reach_m) const {
    const double t_min = distanceToSegment2d(origin_, a, b) / config_.planning_speed_mps;
    const double t_max = std::max(flatNorm(a - origin_), flatNorm(b - origin_)) / config_.planning_speed_mps;
    Vec3 s0, s1;
    return sweep(m, t_min, t_max, s0, s1) && segmentDistance2d(a, b, s0, s1) < m.radius_m + reach_m;
  }
  // extra_margin_m at distance d from the vehicle (ramped in over the first kRampM).
  static constexpr double kRampM = 1.0;
  double extraMargin(double d) const { return extra_margin_m_ * std::min(1.0, d / kRampM); }
  // The stretch mover m sweeps while the vehicle could arrive between t_min and t_max from now.
  bool sweep(const MovingObstacle& m, double t_min, double t_max, Vec3& s0, Vec3& s1) const {
    const double t0 = std::max(0.0, t_min - config_.early_slack_s - config_.slack_growth * t_min);
    const double t1 =
        std::min(config_.prediction_horizon_s, t_max + config_.late_slack_s + config_.slack_growth * t_max);
    if (t0 > config_.prediction_horizon_s) return false;
    s0 = m.centerAt(now_ + t0);
    s1 = m.centerAt(now_ + std::max(t0, t1));
    return true;
  }
  // Body surface to the nearest predicted mover surface at p (infinity: none applies).
  double moverGap(const Vec3& p, double body_r) const {
    double gap = std::numeric_limits<double>::infinity();
    const double t = flatNorm(p - origin_) / config_.planning_speed_mps;
    for (const MovingObstacle& m : movers_) {
      if (p.z() < m.z_min - body_r || p.z() > m.z_max + body_r) continue;
      Vec3 s0, s1;
      if (!sweep(m, t, t, s0, s1)) continue;
      gap = std::min(
          gap, distanceToSegment2d(p, s0, s1) - m.radius_m - extraMargin(flatNorm(p - origin_)) - body_r);
    }
    return gap;
  }
  std::optional<Vec3> closestMoverPoint(const MovingObstacle& m, const Vec3& p) const {
    Vec3 s0, s1;
    const double t = flatNorm(p - origin_) / config_.planning_speed_mps;
    if (!sweep(m, t, t, s0, s1)) return std::nullopt;
    const Vec3 ab = flat(s1 - s0);
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp(flat(p - s0).dot(ab) / len2, 0.0, 1.0) : 0.0;
    Vec3 axis = s0 + s * (s1 - s0);
    axis.z() = std::clamp(p.z(), m.z_min, m.z_max);
    const Vec3 away = flat(p - axis);
    const double n = away.norm(), radius = m.radius_m + extraMargin(flatNorm(p - origin_));
    return n > radius ? Vec3(axis + away * (radius / n)) : p;  // inside: the point itself
  }
  ObstacleQueryPtr base_;
  std::vector<MovingObstacle> movers_;
  Vec3 origin_;
  double now_;
  MotionConfig config_;
  double extra_margin_m_;
};
}  // namespace

ObstacleQueryPtr predictMovers(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, const Vec3& origin,
                               double now_s, const MotionConfig& config, double extra_margin_m) {
  if (!base || movers.empty()) return base;
  return std::make_shared<PredictedQuery>(std::move(base), std::move(movers), origin, now_s, config,
                                          extra_margin_m);
}

// ------------------------------------------------------------------ evasion
namespace {
// Smallest body-to-mover gap over [0, horizon] with the vehicle moving at constant `velocity`
// (climbing or descending with it too: a vehicle coming down onto a mover's top is a threat).
double minGap(const Vec3& p, const Vec3& velocity, const MovingObstacle& m, double now_s, double body_r,
              double horizon_s, double* at_s = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  for (double t = 0.0; t <= horizon_s + 1e-9; t += 0.1) {
    const Vec3 q = p + velocity * t;
    if (q.z() < m.z_min - body_r || q.z() > m.z_max + body_r) continue;
    const double gap = flatNorm(q - m.centerAt(now_s + t)) - m.radius_m - body_r;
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
    best = std::min(best, flatNorm(q - m.centerAt(now_s + t)) - m.radius_m - body_r);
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
                              const ObstacleQuery* map, const MotionConfig& config, double map_margin_m) {
  EvasionDecision d;
  RobotBody map_body = body;  // static obstacles keep the margin planned paths keep
  map_body.radius_m += map_margin_m;
  map_body.size_m += Vec3::Constant(2.0 * map_margin_m);
  const double r = body.boundingRadius();
  double worst = std::numeric_limits<double>::infinity();
  for (const MovingObstacle& m : movers) {
    double at = 0.0;
    const double gap = minGap(p, velocity_mps, m, now_s, r, config.evade_horizon_s, &at);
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
    if (m.id == d.mover_id && flatNorm(m.velocity_mps) > 1e-9) threat_dir = flat(m.velocity_mps).normalized();
  double best_capped = -std::numeric_limits<double>::infinity(), best_perp = -1.0, best_raw = best_capped;
  for (int k = 0; k < 16; ++k) {
    const double a = k * M_PI / 8.0;
    const Vec3 dir(std::cos(a), std::sin(a), 0.0);
    // From a little way out: the mover's own points (in the map, beside the body) must not
    // veto every direction.
    if (map && !map->isSegmentFree(p + dir * 0.4, p + dir * std::max(0.5, config.evade_speed_mps), map_body))
      continue;
    double score = std::numeric_limits<double>::infinity();
    for (const MovingObstacle& m : movers)
      score =
          std::min(score, minGapAccelerating(p, flat(velocity_mps), dir * config.evade_speed_mps,
                                             config.evade_accel_mps2, m, now_s, r, config.evade_horizon_s));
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
    }
  }
  return d;  // direction stays zero when every direction is blocked: the caller holds
}

}  // namespace mavplan::executive
