// The map without the movers' own points (see mover_mask.hpp).
#include <mavplan/executive/mover_mask.hpp>
#include <mavplan/executive/predicted_obstacles.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavplan::executive {

namespace {
class MaskedQuery final : public ObstacleQuery {
 public:
  MaskedQuery(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, double now_s)
      : base_(std::move(base)) {
    const double res = base_->resolution_m();
    for (const MovingObstacle& m : movers) {
      // A coasted mover left no points where it is predicted; what is there (the trunk it merged
      // with) is static and stays.
      if (m.coasted) continue;
      const Vec3 now = m.centerAt(now_s);
      footprints_.push_back(
          {now - horizontal(m.velocity_mps) * kMoverTrailS, now, m.radius_m, m.z_min - res, m.z_max + res});
    }
    // A voxel's centre to its farthest corner: a point answer stands for a cube this big.
    half_diagonal_ = 0.5 * std::sqrt(3.0) * res;
  }

  bool isFree(const Vec3& p, const RobotBody& body) const override {
    if (base_->isFree(p, body)) return true;
    const double r = body.boundingRadius();
    for (const Vec3& q : base_->obstaclesWithin(p, r + half_diagonal_))
      if (!masked(q) && (q - p).norm() - half_diagonal_ < r) return false;
    return true;
  }
  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const override {
    if (base_->isSegmentFree(a, b, body)) return true;
    const double r = body.boundingRadius();
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    for (const Vec3& q : base_->obstaclesWithin(0.5 * (a + b), 0.5 * std::sqrt(len2) + r + half_diagonal_)) {
      if (masked(q)) continue;
      const double f = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      if ((q - (a + f * ab)).norm() - half_diagonal_ < r) return false;
    }
    return true;
  }
  // Never more than the map's: masking only frees, and these feed no plan.
  double clearance(const Vec3& p, const RobotBody& body) const override { return base_->clearance(p, body); }
  std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const override {
    return base_->nearestObstacle(p);
  }
  std::optional<NearestObstacle> roughNearestObstacle(const Vec3& p, double slack_m) const override {
    return base_->roughNearestObstacle(p, slack_m);
  }
  // Masking only frees: where the map has nothing near, neither has the mask; elsewhere the
  // exact test (which applies the mask).
  bool obstacleNear(const Vec3& p, double distance_m, double slack_m) const override {
    // As the map: a NaN point, or a ball of no valid radius, is never "nothing near".
    if (!p.allFinite() || !(distance_m >= 0.0 && distance_m < std::numeric_limits<double>::infinity()))
      return true;
    return base_->obstacleNear(p, distance_m, slack_m) && !isFree(p, RobotBody::sphere(distance_m));
  }
  std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const override {
    std::vector<Vec3> out = base_->obstaclesWithin(center, radius_m);
    out.erase(std::remove_if(out.begin(), out.end(), [&](const Vec3& q) { return masked(q); }), out.end());
    return out;
  }
  void prepare(const RobotBody& body) const override { base_->prepare(body); }
  double resolution_m() const override { return base_->resolution_m(); }

 private:
  struct Footprint {
    Vec3 from, to;  // the centre's trail, oldest first
    double radius_m, z_min, z_max;
  };
  bool masked(const Vec3& q) const {
    for (const Footprint& f : footprints_)
      if (q.z() >= f.z_min && q.z() <= f.z_max && distanceToSegment2d(q, f.from, f.to) <= f.radius_m)
        return true;
    return false;
  }
  ObstacleQueryPtr base_;
  std::vector<Footprint> footprints_;
  double half_diagonal_ = 0.0;
};
}  // namespace

ObstacleQueryPtr maskMovers(ObstacleQueryPtr map, std::vector<MovingObstacle> movers, double now_s) {
  if (!map || movers.empty()) return map;
  return std::make_shared<MaskedQuery>(std::move(map), std::move(movers), now_s);
}

}  // namespace mavplan::executive
