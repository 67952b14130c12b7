#pragma once
// Exact closed-form tests between the robot body and one axis-aligned voxel, shared by the
// voxel map backends and the static worlds' voxel collider (header-only). They give the same answers as
// FCL's sphere/box/capsule-vs-box checks (tests/test_voxel_geometry.cpp compares them on
// thousands of random cases) at a fraction of the cost, which is what keeps isFree cheap.
#include <mavplan/geometry.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace mavplan::maps {

// The voxel grid every backend uses, aligned as OctoMap's (voxel k spans [k, k+1) * res), so
// the same cloud marks the same voxels in every backend.
struct VoxelGrid {
  double res = 0.2;
  double inv_res = 5.0;
  explicit VoxelGrid(double resolution_m = 0.2) : res(resolution_m), inv_res(1.0 / resolution_m) {}
  std::int64_t key(double c) const { return static_cast<std::int64_t>(std::floor(c * inv_res)); }
  double centre(std::int64_t k) const { return (static_cast<double>(k) + 0.5) * res; }
  double half() const { return 0.5 * res; }
};

// Squared distance from p to the box [lo, hi] (0 inside).
inline double sqDistPointAabb(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double v = p[i] < lo[i] ? lo[i] - p[i] : (p[i] > hi[i] ? p[i] - hi[i] : 0.0);
    d2 += v * v;
  }
  return d2;
}

// Squared distance between the segment a-b and the box [lo, hi]. The squared distance from
// a + t(b - a) to the box is convex and piecewise quadratic in t, with pieces split where a
// coordinate crosses a face plane; minimising each piece in closed form gives the exact value.
inline double sqDistSegmentAabb(const Vec3& a, const Vec3& b, const Vec3& lo, const Vec3& hi) {
  const Vec3 d = b - a;
  std::array<double, 8> t{};
  int n = 0;
  t[n++] = 0.0;
  t[n++] = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (double plane : {lo[i], hi[i]}) {
      const double s = (plane - a[i]) / d[i];
      if (s > 0.0 && s < 1.0) t[n++] = s;
    }
  }
  for (int i = 1; i < n; ++i)  // insertion sort: at most 8 values
    for (int j = i; j > 0 && t[j] < t[j - 1]; --j) std::swap(t[j], t[j - 1]);
  double best = std::min(sqDistPointAabb(a, lo, hi), sqDistPointAabb(b, lo, hi));
  for (int k = 0; k + 1 < n; ++k) {
    const double t0 = t[k], t1 = t[k + 1];
    if (t1 - t0 <= 0.0) continue;
    const double tm = 0.5 * (t0 + t1);
    // f(t) = A t^2 + B t + C over the axes outside the box on this piece.
    double A = 0.0, B = 0.0, C = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = a[i] + tm * d[i];
      double bound;
      if (x < lo[i])
        bound = lo[i];
      else if (x > hi[i])
        bound = hi[i];
      else
        continue;
      const double e = a[i] - bound;
      A += d[i] * d[i];
      B += 2.0 * d[i] * e;
      C += e * e;
    }
    if (A <= 0.0) {
      best = std::min(best, C);
      continue;
    }
    const double ts = std::clamp(-B / (2.0 * A), t0, t1);
    best = std::min(best, std::max(0.0, (A * ts + B) * ts + C));
  }
  return best;
}

// The voxel box of a voxel centre.
struct VoxelBox {
  Vec3 lo, hi;
};
inline VoxelBox voxelBox(const Vec3& centre, double half) {
  const Vec3 h = Vec3::Constant(half);
  return {centre - h, centre + h};
}

// Sphere at p with radius r against the voxel centred at c: exact (touching counts, as in FCL).
inline bool sphereHitsVoxel(const Vec3& p, double r, const Vec3& c, double half) {
  const VoxelBox v = voxelBox(c, half);
  return sqDistPointAabb(p, v.lo, v.hi) <= r * r;
}

// Axis-aligned box (centre p, half extents hb) against a voxel: exact overlap test.
inline bool boxHitsVoxel(const Vec3& p, const Vec3& hb, const Vec3& c, double half) {
  return ((p - c).cwiseAbs().array() <= hb.array() + half).all();
}

// Capsule (segment a-b, radius r: the volume a sphere sweeps) against a voxel: exact.
inline bool capsuleHitsVoxel(const Vec3& a, const Vec3& b, double r, const Vec3& c, double half) {
  const VoxelBox v = voxelBox(c, half);
  return sqDistSegmentAabb(a, b, v.lo, v.hi) <= r * r;
}

// Separation between two axis-aligned boxes given by centre and half extents (0 if they overlap).
inline double aabbDistance(const Vec3& c1, const Vec3& h1, const Vec3& c2, const Vec3& h2) {
  const Vec3 gap = ((c1 - c2).cwiseAbs() - h1 - h2).cwiseMax(0.0);
  return gap.norm();
}

}  // namespace mavplan::maps
