#pragma once
// The ObstacleQuery answers every voxel backend shares, written once over two primitives a
// backend's snapshot provides (CRTP, so the per-voxel predicate inlines):
//
//   template <class F> bool anyVoxel(const Vec3& lo, const Vec3& hi, F&& hit) const;
//     true when hit(centre) is true for some occupied voxel whose centre lies in [lo, hi]
//     (may stop at the first);
//   template <class F> void forEachVoxel(const Vec3& lo, const Vec3& hi, F&& f) const;
//     f(centre) for every occupied voxel whose centre lies in [lo, hi];
//   std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const;
//
// Collision semantics are those of FclWorld (docs/collision.md): a sphere body is exact, its
// sweep (a capsule) is exact, an axis-aligned box body is exact, and the box sweep is the same
// conservative cover-and-halve scheme with the same spacing bound.
#include <mavplan/voxel_geometry.hpp>

#include <mavplan/obstacle_query.hpp>

#include <limits>

namespace mavplan::maps {

template <class Derived>
class VoxelQueryBase : public ObstacleQuery {
 public:
  explicit VoxelQueryBase(double resolution_m) : grid_(resolution_m) {}

  bool isFree(const Vec3& p, const RobotBody& body) const override {
    if (!p.allFinite()) return false;
    const double h = grid_.half();
    if (body.shape == RobotBody::Shape::Sphere) {
      const double r = body.radius_m;
      const Vec3 reach = Vec3::Constant(r + h);
      return !self().anyVoxel(p - reach, p + reach,
                              [&](const Vec3& c) { return sphereHitsVoxel(p, r, c, h); });
    }
    return boxFree(p, 0.5 * body.size_m);
  }

  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const override {
    if (!a.allFinite() || !b.allFinite()) return false;
    if ((b - a).norm() < 1e-12) return isFree(a, body);
    const double h = grid_.half();
    if (body.shape == RobotBody::Shape::Sphere) {
      const double r = body.radius_m;
      const Vec3 reach = Vec3::Constant(r + h);
      return !self().anyVoxel(a.cwiseMin(b) - reach, a.cwiseMax(b) + reach,
                              [&](const Vec3& c) { return capsuleHitsVoxel(a, b, r, c, h); });
    }
    // As FclWorld: half the finer of the resolution and the body's smallest half-size.
    const double spacing = std::max(0.5 * std::min(grid_.res, 0.5 * body.size_m.minCoeff()), 1e-6);
    return boxSweepFree(a, b, 0.5 * body.size_m, spacing);
  }

  double clearance(const Vec3& p, const RobotBody& body) const override {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const auto nearest = self().nearestObstacle(p);
    if (!nearest) return kInf;
    if (body.shape == RobotBody::Shape::Sphere) return nearest->distance_m - body.radius_m;
    // Box: the voxel nearest the body lies within the nearest voxel's distance of the centre's
    // box (the centre is inside the body), so searching that inflated box is exact.
    const Vec3 hb = 0.5 * body.size_m;
    const Vec3 hv = Vec3::Constant(grid_.half());
    const Vec3 reach = hb.array() + nearest->distance_m + grid_.res;
    double best = kInf;
    double depth = 0.0;
    self().forEachVoxel(p - reach, p + reach, [&](const Vec3& c) {
      const double d = aabbDistance(p, hb, c, hv);
      best = std::min(best, d);
      if (d <= 0.0) {  // overlap: the shallowest axis is how far the body must move out
        const Vec3 overlap = hb + hv - (p - c).cwiseAbs();
        depth = std::max(depth, overlap.minCoeff());
      }
    });
    return best > 0.0 ? best : -depth;
  }

  std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const override {
    std::vector<Vec3> out;
    if (!(radius_m >= 0.0) || !center.allFinite()) return out;
    const Vec3 reach = Vec3::Constant(radius_m);
    const double r2 = radius_m * radius_m;
    self().forEachVoxel(center - reach, center + reach, [&](const Vec3& c) {
      if ((c - center).squaredNorm() <= r2) out.push_back(c);
    });
    return out;
  }

  double resolution_m() const override { return grid_.res; }

 protected:
  const VoxelGrid& grid() const { return grid_; }

  // The point of the voxel at `c` closest to p, and its distance (0 inside).
  NearestObstacle closestOnVoxel(const Vec3& p, const Vec3& c) const {
    const Vec3 h = Vec3::Constant(grid_.half());
    const Vec3 q = p.cwiseMax(c - h).cwiseMin(c + h);
    return {q, (q - p).norm()};
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }

  bool boxFree(const Vec3& p, const Vec3& hb) const {
    const double h = grid_.half();
    const Vec3 reach = hb.array() + h;
    return !self().anyVoxel(p - reach, p + reach, [&](const Vec3& c) { return boxHitsVoxel(p, hb, c, h); });
  }

  // Cover the box's sweep over a-b by one AABB; if that collides, halve down to `spacing`
  // (see FclWorld::Impl::boxSweepFree and docs/collision.md for the bound).
  bool boxSweepFree(const Vec3& a, const Vec3& b, const Vec3& hb, double spacing) const {
    const Vec3 d = b - a;
    if (boxFree(0.5 * (a + b), hb + 0.5 * d.cwiseAbs())) return true;
    if (d.norm() <= spacing) return false;
    const Vec3 mid = 0.5 * (a + b);
    return boxSweepFree(a, mid, hb, spacing) && boxSweepFree(mid, b, hb, spacing);
  }

  VoxelGrid grid_;
};

}  // namespace mavplan::maps
