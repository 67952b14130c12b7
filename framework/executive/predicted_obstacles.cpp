// Movers' predicted occupancy wrapped around a map snapshot (see predicted_obstacles.hpp).
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/speed_profile.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace mavplan::executive {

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

double sweepDistance2d(const MovingObstacle& m, double now_s, double t0_s, double t1_s, const Vec3& p) {
  constexpr double kTurnRad = 0.2;  // as PredictedQuery's chords
  const int chords =
      std::clamp(static_cast<int>(std::ceil(std::abs(m.yaw_rate_rps) * (t1_s - t0_s) / kTurnRad)), 1, 64);
  double best = std::numeric_limits<double>::infinity();
  Vec3 a = m.centerAt(now_s + t0_s);
  for (int i = 1; i <= chords; ++i) {
    const Vec3 b = m.centerAt(now_s + t0_s + (t1_s - t0_s) * i / chords);
    best = std::min(best, distanceToSegment2d(p, a, b));
    a = b;
  }
  return best;
}

// ------------------------------------------------------------------ prediction
namespace {
class PredictedQuery final : public ObstacleQuery {
 public:
  PredictedQuery(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, const Vec3& origin, double now_s,
                 const MotionConfig& c, double extra_margin_m, std::shared_ptr<const SpeedProfile> timed)
      : base_(std::move(base)),
        movers_(std::move(movers)),
        origin_(origin),
        now_(now_s),
        config_(c),
        extra_margin_m_(extra_margin_m),
        timed_(std::move(timed)) {}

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
    return withMovers(p, base_->nearestObstacle(p));
  }
  std::optional<NearestObstacle> roughNearestObstacle(const Vec3& p, double slack_m) const override {
    return withMovers(p, base_->roughNearestObstacle(p, slack_m));
  }
  // The map's rough answer, or a predicted mover within distance_m (exactly, as isFree).
  bool obstacleNear(const Vec3& p, double distance_m, double slack_m) const override {
    return base_->obstacleNear(p, distance_m, slack_m) || moverGap(p, distance_m) <= 0.0;
  }
  std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const override {
    std::vector<Vec3> out = base_->obstaclesWithin(center, radius_m);
    for (const MovingObstacle& m : movers_) {
      const auto point = closestMoverPoint(m, center);
      if (point && (*point - center).norm() <= radius_m) out.push_back(*point);
    }
    return out;
  }
  // The map's per-body structures (a voxel snapshot's dilated grids) are built now, as for the
  // bare map. Its occupancyGrid is not passed on: that grid knows nothing of the movers.
  void prepare(const RobotBody& body) const override { base_->prepare(body); }
  double resolution_m() const override { return base_->resolution_m(); }

 private:
  // `best` (the map's answer), or the closest point of a predicted mover if nearer.
  std::optional<NearestObstacle> withMovers(const Vec3& p, std::optional<NearestObstacle> best) const {
    for (const MovingObstacle& m : movers_) {
      const auto point = closestMoverPoint(m, p);
      if (!point) continue;
      const double d = (*point - p).norm();
      if (!best || d < best->distance_m) best = NearestObstacle{*point, d};
    }
    return best;
  }
  // Pieces a segment is timed in: at 1.5 m/s a piece takes ~0.17 s, well inside the slack.
  static constexpr double kPieceM = 0.25;
  // The piece a-b comes (horizontally) within m's radius + reach_m of where m is while the
  // vehicle could be on the piece.
  bool pieceHits(const MovingObstacle& m, const Vec3& a, const Vec3& b, double reach_m) const {
    double t_min = 0.0, t_max = 0.0;
    if (timed_) {
      const auto [a_min, a_max] = timedWindow(a);
      const auto [b_min, b_max] = timedWindow(b);
      t_min = std::min(a_min, b_min);
      t_max = std::max(a_max, b_max);
    } else {
      t_min = distanceToSegment2d(origin_, a, b) / config_.planning_speed_mps;
      t_max = std::max(horizontalNorm(a - origin_), horizontalNorm(b - origin_)) / config_.planning_speed_mps;
    }
    Sweep w;
    if (!sweep(m, t_min, t_max, w)) return false;
    for (int i = 0; i + 1 < w.n; ++i)
      if (segmentDistance2d(a, b, w.p[i], w.p[i + 1]) < m.radius_m + reach_m) return true;
    return false;
  }
  // extra_margin_m at distance d from the vehicle (ramped in over the first kRampM).
  static constexpr double kRampM = 1.0;
  double extraMargin(double d) const { return extra_margin_m_ * std::min(1.0, d / kRampM); }
  // The stretch mover m sweeps while the vehicle could arrive between t_min and t_max from now:
  // a polyline (a turning mover's arc in chords of at most kSweepTurnRad; a straight one: one).
  static constexpr int kSweepPoints = 9;
  static constexpr double kSweepTurnRad = 0.2;  // sagitta under 0.5 % of the radius per chord
  struct Sweep {
    std::array<Vec3, kSweepPoints> p;
    int n = 0;
  };
  bool sweep(const MovingObstacle& m, double t_min, double t_max, Sweep& w) const {
    if (!std::isfinite(t_min)) return false;  // a point a timed plan never reaches
    const double t0 = std::max(0.0, t_min - config_.early_slack_s - config_.slack_growth * t_min);
    const double t1 = std::max(t0, std::min(config_.prediction_horizon_s,
                                            t_max + config_.late_slack_s + config_.slack_growth * t_max));
    if (t0 > config_.prediction_horizon_s) return false;
    const double turn = std::abs(m.yaw_rate_rps) * (t1 - t0);
    const int chords = std::clamp(static_cast<int>(std::ceil(turn / kSweepTurnRad)), 1, kSweepPoints - 1);
    w.n = chords + 1;
    for (int i = 0; i <= chords; ++i) w.p[i] = m.centerAt(now_ + t0 + (t1 - t0) * i / chords);
    return true;
  }
  // The point of the sweep closest to p (horizontally).
  static Vec3 closestOnSweep(const Sweep& w, const Vec3& p) {
    Vec3 best = w.p[0];
    double best_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i + 1 < w.n; ++i) {  // n >= 2
      const Vec3& a = w.p[i];
      const Vec3& b = w.p[i + 1];
      const Vec3 ab = horizontal(b - a);
      const double len2 = ab.squaredNorm();
      const double s = len2 > 0.0 ? std::clamp(horizontal(p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const Vec3 q = a + s * (b - a);
      const double d = horizontalNorm(p - q);
      if (d < best_d) best_d = d, best = q;
    }
    return best;
  }
  // Body surface to the nearest predicted mover surface at p (infinity: none applies).
  double moverGap(const Vec3& p, double body_r) const {
    double gap = std::numeric_limits<double>::infinity();
    const auto [t_min, t_max] = pointWindow(p);
    for (const MovingObstacle& m : movers_) {
      if (p.z() < m.z_min - body_r || p.z() > m.z_max + body_r) continue;
      Sweep w;
      if (!sweep(m, t_min, t_max, w)) continue;
      gap = std::min(gap, horizontalNorm(p - closestOnSweep(w, p)) - m.radius_m -
                              extraMargin(horizontalNorm(p - origin_)) - body_r);
    }
    return gap;
  }
  std::optional<Vec3> closestMoverPoint(const MovingObstacle& m, const Vec3& p) const {
    Sweep w;
    const auto [t_min, t_max] = pointWindow(p);
    if (!sweep(m, t_min, t_max, w)) return std::nullopt;
    Vec3 axis = closestOnSweep(w, p);
    axis.z() = std::clamp(p.z(), m.z_min, m.z_max);
    const Vec3 away = horizontal(p - axis);
    const double n = away.norm(), radius = m.radius_m + extraMargin(horizontalNorm(p - origin_));
    return n > radius ? Vec3(axis + away * (radius / n)) : p;  // inside: the point itself
  }
  // When the vehicle is at p, in seconds from now: distance / planning speed, or under a timed
  // plan the schedule's times at the path point nearest p (timedWindow).
  std::pair<double, double> pointWindow(const Vec3& p) const {
    if (timed_) return timedWindow(p);
    const double t = horizontalNorm(p - origin_) / config_.planning_speed_mps;
    return {t, t};
  }
  // Within kOnPathM of the timed path: from the schedule's first to its last time at that arc
  // length (+inf for a point it never reaches). Further off, beyond the end of a schedule that
  // reaches it: from its end at the planning speed; off a schedule that waits: not reached.
  static constexpr double kOnPathM = 0.3;
  std::pair<double, double> timedWindow(const Vec3& p) const {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double off = 0.0;
    const double s = timed_->project(p, &off);
    if (off <= kOnPathM) {
      const double enter = timed_->enterTime(s);
      if (enter == kInf) return {kInf, kInf};
      const double lo = std::max(0.0, enter - now_);
      return {lo, std::max(lo, timed_->leaveTime(s) - now_)};
    }
    if (!timed_->reachesEnd()) return {kInf, kInf};
    const double t = std::max(0.0, timed_->endTime() - now_) +
                     horizontalNorm(p - timed_->path().back()) / config_.planning_speed_mps;
    return {t, t};
  }
  ObstacleQueryPtr base_;
  std::vector<MovingObstacle> movers_;
  Vec3 origin_;
  double now_;
  MotionConfig config_;
  double extra_margin_m_;
  std::shared_ptr<const SpeedProfile> timed_;
};
}  // namespace

ObstacleQueryPtr predictMovers(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, const Vec3& origin,
                               double now_s, const MotionConfig& config, double extra_margin_m,
                               std::shared_ptr<const SpeedProfile> timed) {
  if (!base || movers.empty()) return base;
  return std::make_shared<PredictedQuery>(std::move(base), std::move(movers), origin, now_s, config,
                                          extra_margin_m, std::move(timed));
}

// ------------------------------------------------------------------ evasion

}  // namespace mavplan::executive
