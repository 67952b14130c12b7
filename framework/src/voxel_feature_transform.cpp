#include "voxel_feature_transform.hpp"

#include "voxel_collider.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

namespace mavplan::detail {

namespace {

constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();

// One 1-D pass of the transform along a line of n cells, `stride` apart from `first`: the
// squared distance of each cell becomes min over sites s of (i - s)² + f(s), the nearest site's
// feature is carried along. Sites with f = kNone do not exist. Scratch vectors are reused.
struct LinePass {
  std::vector<std::int64_t> f, site;
  std::vector<std::int32_t> feature;
  std::vector<double> bound;  // where site k of the envelope starts to win

  void run(std::int64_t* dist, std::int32_t* features, std::int64_t first, std::int64_t stride,
           std::int64_t n) {
    f.resize(static_cast<std::size_t>(n));
    feature.resize(static_cast<std::size_t>(n));
    site.resize(static_cast<std::size_t>(n));
    bound.resize(static_cast<std::size_t>(n) + 1);
    for (std::int64_t i = 0; i < n; ++i) {
      f[i] = dist[first + i * stride];
      feature[i] = features[first + i * stride];
    }
    // The lower envelope of the parabolas (i - s)² + f(s) over the existing sites.
    std::int64_t k = -1;
    auto meet = [&](std::int64_t q, std::int64_t p) {  // where parabola q overtakes parabola p
      return (static_cast<double>(f[q] + q * q) - static_cast<double>(f[p] + p * p)) /
             static_cast<double>(2 * (q - p));
    };
    for (std::int64_t q = 0; q < n; ++q) {
      if (f[q] == kNone) continue;
      double s = -std::numeric_limits<double>::infinity();
      while (k >= 0) {
        s = meet(q, site[k]);
        if (s > bound[k]) break;
        --k;
      }
      ++k;
      site[k] = q;
      bound[k] = k == 0 ? -std::numeric_limits<double>::infinity() : s;
      bound[k + 1] = std::numeric_limits<double>::infinity();
    }
    if (k < 0) return;  // no site on this line: it stays without one
    std::int64_t j = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      while (bound[j + 1] < static_cast<double>(i)) ++j;
      const std::int64_t s = site[j], d = i - s;
      dist[first + i * stride] = d * d + f[s];
      features[first + i * stride] = feature[s];
    }
  }
};

}  // namespace

std::vector<std::int32_t> nearestOccupiedCells(const CellBits& occupied, std::int64_t pad) {
  const std::int64_t nx = occupied.nx + 2 * pad, ny = occupied.ny + 2 * pad, nz = occupied.nz + 2 * pad;
  const std::size_t cells = static_cast<std::size_t>(nx * ny * nz);
  std::vector<std::int32_t> features(cells, -1);
  std::vector<std::int64_t> dist(cells, kNone);
  for (std::int64_t z = 0; z < occupied.nz; ++z)
    for (std::int64_t y = 0; y < occupied.ny; ++y)
      for (std::int64_t x = 0; x < occupied.nx; ++x)
        if (occupied.get(x, y, z)) {
          const std::int64_t i = ((z + pad) * ny + y + pad) * nx + x + pad;
          dist[i] = 0;
          features[i] = static_cast<std::int32_t>(i);
        }
  LinePass line;
  for (std::int64_t z = 0; z < nz; ++z)
    for (std::int64_t y = 0; y < ny; ++y) line.run(dist.data(), features.data(), (z * ny + y) * nx, 1, nx);
  for (std::int64_t z = 0; z < nz; ++z)
    for (std::int64_t x = 0; x < nx; ++x) line.run(dist.data(), features.data(), z * ny * nx + x, nx, ny);
  for (std::int64_t y = 0; y < ny; ++y)
    for (std::int64_t x = 0; x < nx; ++x) line.run(dist.data(), features.data(), y * nx + x, nx * ny, nz);
  return features;
}

std::optional<VoxelCollider::Distance> VoxelCollider::roughDistanceTo(const Vec3& p) const {
  const std::int64_t n[3] = {occupied_.nx + 2 * kFieldPad, occupied_.ny + 2 * kFieldPad,
                             occupied_.nz + 2 * kFieldPad};
  if (n[0] * n[1] * n[2] > kMaxFieldCells) return std::nullopt;
  // Built by the first call wherever p is, so a planner's setup() can pay for it.
  std::call_once(field_once_, [this] { field_ = nearestOccupiedCells(occupied_, kFieldPad); });
  std::int64_t cell[3];
  for (int i = 0; i < 3; ++i) {
    const double u = p[i] * inv_res_ - static_cast<double>(origin_[i] - kFieldPad);
    if (!(u >= 0.0 && u < static_cast<double>(n[i]))) return std::nullopt;  // also NaN
    cell[i] = static_cast<std::int64_t>(u);
  }
  const std::int32_t nearest = field_[static_cast<std::size_t>((cell[2] * n[1] + cell[1]) * n[0] + cell[0])];
  if (nearest < 0) return std::nullopt;  // (an empty grid: build() never makes one)
  const std::int64_t v[3] = {nearest % n[0], (nearest / n[0]) % n[1], nearest / (n[0] * n[1])};
  Distance d;
  for (int i = 0; i < 3; ++i) {
    const double lo = static_cast<double>(origin_[i] - kFieldPad + v[i]) * res_;
    d.closest[i] = std::clamp(p[i], lo, lo + res_);
  }
  d.gap = (d.closest - p).norm();
  return d;
}

}  // namespace mavplan::detail
