#include "voxel_collider.hpp"

#include <mavplan/voxel_geometry.hpp>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mavplan::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Grid keys of coordinates beyond this are outside every grid (OctoMap keys span ±2^15 cells).
constexpr double kKeyLimit = 1e12;

// floor(x) as an integer for |x| < 2^62, inline: std::floor is a libm call unless the target
// has SSE4.1, and the cell walks take several per query. Callers keep x within kKeyLimit.
inline std::int64_t floorKey(double x) {
  const auto t = static_cast<std::int64_t>(x);  // towards zero
  return t - static_cast<std::int64_t>(x < static_cast<double>(t));
}

// Bits of one row shifted towards higher x by s (s >= 1), within `n` words.
void shiftUp(const std::uint64_t* in, std::uint64_t* out, std::int64_t n, std::int64_t s) {
  const std::int64_t words = s >> 6, bits = s & 63;
  for (std::int64_t i = n - 1; i >= 0; --i) {
    const std::int64_t j = i - words;
    std::uint64_t v = 0;
    if (j >= 0) {
      v = in[j] << bits;
      if (bits != 0 && j >= 1) v |= in[j - 1] >> (64 - bits);
    }
    out[i] = v;
  }
}

void shiftDown(const std::uint64_t* in, std::uint64_t* out, std::int64_t n, std::int64_t s) {
  const std::int64_t words = s >> 6, bits = s & 63;
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t j = i + words;
    std::uint64_t v = 0;
    if (j < n) {
      v = in[j] >> bits;
      if (bits != 0 && j + 1 < n) v |= in[j + 1] << (64 - bits);
    }
    out[i] = v;
  }
}

// row := row dilated by w cells along x (each set bit also sets its w neighbours each side).
void dilateRow(std::uint64_t* row, std::int64_t n, std::int64_t w, std::vector<std::uint64_t>& scratch) {
  scratch.resize(static_cast<std::size_t>(2 * n));
  std::uint64_t* up = scratch.data();
  std::uint64_t* down = scratch.data() + n;
  // Dilating by s after dilating by t dilates by t + s: 1, 2, 4, ... up to w in log steps.
  for (std::int64_t done = 0, step = 1; done < w; step *= 2) {
    const std::int64_t s = std::min(step, w - done);
    shiftUp(row, up, n, s);
    shiftDown(row, down, n, s);
    for (std::int64_t i = 0; i < n; ++i) row[i] |= up[i] | down[i];
    done += s;
  }
}

// One row offset of a dilation stencil: cells (±0..w, dy, dz) around each occupied voxel.
struct StencilRow {
  std::int64_t dy, dz, w;
};

// The stencils of a body in cells (see the header for maybe/sure). For a sphere of radius R the
// closed cell c grown by the margin reaches voxel o iff the gaps g(d) = max(0, |d| - 1) per axis
// satisfy sum g² <= ((R + margin)/res)²; every point of cell c lies within R of voxel o iff
// sum d² <= (R/res)². For a box of half extents h the tests are |d_i| <= (h_i + margin)/res + 1
// and |d_i| <= h_i/res per axis.
std::vector<StencilRow> maybeStencil(const RobotBody& body, double res, double margin) {
  std::vector<StencilRow> rows;
  if (body.shape == RobotBody::Shape::Sphere) {
    const double rho = (body.radius_m + margin) / res, rho2 = rho * rho;
    const auto k = static_cast<std::int64_t>(std::floor(rho)) + 1;
    auto gap = [](std::int64_t d) { return std::max<std::int64_t>(0, std::abs(d) - 1); };
    for (std::int64_t dz = -k; dz <= k; ++dz)
      for (std::int64_t dy = -k; dy <= k; ++dy) {
        const double s = static_cast<double>(gap(dy) * gap(dy) + gap(dz) * gap(dz));
        if (s <= rho2)
          rows.push_back({dy, dz, static_cast<std::int64_t>(std::floor(std::sqrt(rho2 - s))) + 1});
      }
    return rows;
  }
  std::int64_t k[3];
  for (int i = 0; i < 3; ++i)
    k[i] = static_cast<std::int64_t>(std::floor((0.5 * body.size_m[i] + margin) / res)) + 1;
  for (std::int64_t dz = -k[2]; dz <= k[2]; ++dz)
    for (std::int64_t dy = -k[1]; dy <= k[1]; ++dy) rows.push_back({dy, dz, k[0]});
  return rows;
}

// Rounding may make a cell "sure" whose far corner lies up to 1e-9 of the body's size outside
// the body's reach: such a point is called blocked though its clearance is below 1 nm.
constexpr double kSureSlack = 1.0 + 1e-9;

std::vector<StencilRow> sureStencil(const RobotBody& body, double res) {
  std::vector<StencilRow> rows;
  if (body.shape == RobotBody::Shape::Sphere) {
    const double rho = body.radius_m / res * kSureSlack, rho2 = rho * rho;
    const auto k = static_cast<std::int64_t>(std::floor(rho));
    for (std::int64_t dz = -k; dz <= k; ++dz)
      for (std::int64_t dy = -k; dy <= k; ++dy) {
        const double s = static_cast<double>(dy * dy + dz * dz);
        if (s <= rho2) rows.push_back({dy, dz, static_cast<std::int64_t>(std::floor(std::sqrt(rho2 - s)))});
      }
    return rows;
  }
  std::int64_t k[3];
  for (int i = 0; i < 3; ++i)
    k[i] = static_cast<std::int64_t>(std::floor(0.5 * body.size_m[i] / res * kSureSlack));
  for (std::int64_t dz = -k[2]; dz <= k[2]; ++dz)
    for (std::int64_t dy = -k[1]; dy <= k[1]; ++dy) rows.push_back({dy, dz, k[0]});
  return rows;
}

// A box whose half extents are whole numbers of voxels: then the centres that touch a voxel form exactly a
// union of closed grid cells (voxel o reaches [o - h, o + 1 + h] voxels), so "sure" is the whole answer and
// there is no band: a cell outside it meets the reachable set on its faces at most (zero clearance).
bool gridAlignedBox(const RobotBody& body, double res) {
  if (body.shape != RobotBody::Shape::Box) return false;
  for (int i = 0; i < 3; ++i) {
    const double k = 0.5 * body.size_m[i] / res;
    if (std::abs(k - std::round(k)) > 1e-9 * std::max(1.0, k)) return false;
  }
  return true;
}

std::int64_t extent(const std::vector<StencilRow>& rows, std::int64_t StencilRow::*member) {
  std::int64_t e = 0;
  for (const auto& r : rows) e = std::max(e, std::abs(r.*member));
  return e;
}

bool sameBody(const RobotBody& x, const RobotBody& y) {
  if (x.shape != y.shape) return false;
  return x.shape == RobotBody::Shape::Sphere ? x.radius_m == y.radius_m : x.size_m == y.size_m;
}

// Half extents of the box around a body centre that holds every voxel centre the body can touch.
Vec3 reachOf(const RobotBody& body, double half_voxel) {
  return body.shape == RobotBody::Shape::Sphere ? Vec3::Constant(body.radius_m + half_voxel)
                                                : Vec3(0.5 * body.size_m.array() + half_voxel);
}

}  // namespace

void CellBits::resize(std::int64_t x, std::int64_t y, std::int64_t z) {
  nx = x;
  ny = y;
  nz = z;
  words_per_row = (x + 63) / 64;
  words.assign(static_cast<std::size_t>(words_per_row * y * z), 0);
}

struct VoxelCollider::Dilation {
  RobotBody body;
  std::int64_t origin[3] = {0, 0, 0};  // key of cell (0, 0, 0)
  // The same origin and the grid's size as doubles, for isFree's range test before any integer
  // conversion (set with the bitmaps).
  double origin_d[3] = {0.0, 0.0, 0.0};
  double size_d[3] = {0.0, 0.0, 0.0};
  CellBits maybe, sure;
  // Per cell, the L∞ distance in cells to the nearest "maybe" cell (0 on one, capped at 255);
  // empty for grids above kMaxRadiusCells. A segment walk jumps across such clear cubes.
  std::vector<std::uint8_t> clear_radius;
  std::size_t index(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((z * maybe.ny + y) * maybe.nx + x);
  }
};

namespace {

// Cells above this walk every cell (the radius map costs a byte per cell).
constexpr std::int64_t kMaxRadiusCells = std::int64_t{1} << 27;

// L∞ distance transform of the maybe bitmap: two chamfer passes over the 26-neighbourhood with
// unit weights (exact for the L∞ metric), saturating at 255. The outermost layer is never maybe
// (the dilation pads one spare cell) and is given radius 1, a safe under-estimate that keeps
// the passes free of bounds checks.
void computeClearRadius(VoxelCollider::Dilation& d) {
  const std::int64_t nx = d.maybe.nx, ny = d.maybe.ny, nz = d.maybe.nz;
  if (nx * ny * nz > kMaxRadiusCells || nx < 3 || ny < 3 || nz < 3) return;
  std::vector<std::uint8_t>& r = d.clear_radius;
  r.assign(static_cast<std::size_t>(nx * ny * nz), 1);
  for (std::int64_t z = 1; z + 1 < nz; ++z)
    for (std::int64_t y = 1; y + 1 < ny; ++y)
      for (std::int64_t x = 1; x + 1 < nx; ++x) r[d.index(x, y, z)] = d.maybe.get(x, y, z) ? 0 : 255;
  // The 13 neighbours before a cell in x-fastest order, as index offsets.
  std::vector<std::ptrdiff_t> before;
  for (std::int64_t dz = -1; dz <= 0; ++dz)
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx)
        if (dz < 0 || dy < 0 || (dy == 0 && dx < 0)) before.push_back((dz * ny + dy) * nx + dx);
  std::uint8_t* v = r.data();
  for (std::int64_t z = 1; z + 1 < nz; ++z)
    for (std::int64_t y = 1; y + 1 < ny; ++y)
      for (std::int64_t x = 1, i = static_cast<std::int64_t>(d.index(1, y, z)); x + 1 < nx; ++x, ++i) {
        if (v[i] == 0) continue;
        unsigned best = v[i];
        for (std::ptrdiff_t o : before) best = std::min<unsigned>(best, v[i + o] + 1u);
        v[i] = static_cast<std::uint8_t>(best);
      }
  for (std::int64_t z = nz - 2; z >= 1; --z)
    for (std::int64_t y = ny - 2; y >= 1; --y)
      for (std::int64_t x = nx - 2, i = static_cast<std::int64_t>(d.index(nx - 2, y, z)); x >= 1; --x, --i) {
        if (v[i] == 0) continue;
        unsigned best = v[i];
        for (std::ptrdiff_t o : before) best = std::min<unsigned>(best, v[i - o] + 1u);
        v[i] = static_cast<std::uint8_t>(best);
      }
}

}  // namespace

VoxelCollider::~VoxelCollider() = default;

std::unique_ptr<VoxelCollider> VoxelCollider::build(const octomap::OcTree& tree) {
  std::unique_ptr<VoxelCollider> c(new VoxelCollider());
  c->res_ = tree.getResolution();
  c->inv_res_ = 1.0 / c->res_;
  // Each occupied leaf as a key range [lo, lo + n) per axis; pruned leaves cover 2^k voxels.
  struct Range {
    std::int64_t lo[3];
    std::int64_t n;
  };
  std::vector<Range> leaves;
  std::int64_t lo[3] = {std::numeric_limits<std::int64_t>::max(), 0, 0}, hi[3] = {0, 0, 0};
  for (int i = 1; i < 3; ++i) lo[i] = lo[0];
  for (int i = 0; i < 3; ++i) hi[i] = std::numeric_limits<std::int64_t>::min();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    Range r;
    r.n = std::llround(it.getSize() * c->inv_res_);
    for (int i = 0; i < 3; ++i) {
      const double centre = tree.keyToCoord(it.getKey()[i], it.getDepth());  // double precision
      r.lo[i] = std::llround((centre - 0.5 * it.getSize()) * c->inv_res_);
      lo[i] = std::min(lo[i], r.lo[i]);
      hi[i] = std::max(hi[i], r.lo[i] + r.n - 1);
    }
    leaves.push_back(r);
  }
  if (leaves.empty()) return nullptr;
  const std::int64_t nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, nz = hi[2] - lo[2] + 1;
  if (static_cast<double>(nx) * static_cast<double>(ny) * static_cast<double>(nz) >
      static_cast<double>(kMaxCells))
    return nullptr;
  for (int i = 0; i < 3; ++i) c->origin_[i] = lo[i];
  c->occupied_.resize(nx, ny, nz);
  for (const Range& r : leaves)
    for (std::int64_t z = 0; z < r.n; ++z)
      for (std::int64_t y = 0; y < r.n; ++y)
        for (std::int64_t x = 0; x < r.n; ++x)
          c->occupied_.set(r.lo[0] - lo[0] + x, r.lo[1] - lo[1] + y, r.lo[2] - lo[2] + z);
  for (std::uint64_t w : c->occupied_.words)
    c->occupied_count_ += static_cast<std::size_t>(__builtin_popcountll(w));
  return c;
}

// Lock-free for the first kPublished bodies: planners alternate between the robot and probe
// spheres (the trajectory-aware sampler's), so a one-entry cache missed on every other query.
inline const VoxelCollider::Dilation* VoxelCollider::publishedFor(const RobotBody& body) const {
  const std::size_t published = published_count_.load(std::memory_order_acquire);
  for (std::size_t i = 0; i < published; ++i)
    if (const Dilation* d = published_[i].load(std::memory_order_relaxed); sameBody(d->body, body)) return d;
  return nullptr;
}

const VoxelCollider::Dilation& VoxelCollider::dilationFor(const RobotBody& body) const {
  if (const Dilation* d = publishedFor(body)) return *d;
  // A size that is NaN, negative or infinite has no dilation: the stencils would convert it to
  // an integer (undefined), and NaN never equals itself, so each query would build another.
  // Only here, off the hot path (a valid body is found above); the caller's solve() turns the
  // throw into a failure that names it.
  const bool sphere = body.shape == RobotBody::Shape::Sphere;
  if (sphere ? !(body.radius_m >= 0.0 && body.radius_m < kInf)
             : !(body.size_m.array() >= 0.0).all() || !body.size_m.allFinite())
    throw std::invalid_argument(sphere ? "voxel collision query with a sphere of no valid radius (" +
                                             std::to_string(body.radius_m) + " m)"
                                       : "voxel collision query with a box of no valid size (" +
                                             std::to_string(body.size_m.x()) + " x " +
                                             std::to_string(body.size_m.y()) + " x " +
                                             std::to_string(body.size_m.z()) + " m)");
  std::lock_guard<std::mutex> lock(dilations_mutex_);
  for (const auto& d : dilations_)
    if (sameBody(d->body, body)) return *d;
  auto d = std::make_unique<Dilation>();
  d->body = body;
  const std::vector<StencilRow> sure = sureStencil(body, res_);
  const std::vector<StencilRow> maybe =
      gridAlignedBox(body, res_) ? sure : maybeStencil(body, res_, kMargin_m);
  // The dilated grid pads the occupied one by the maybe stencil's reach on every side, plus one
  // cell that is never "maybe": rounding where a segment is clipped to the box stays harmless.
  const std::int64_t pad[3] = {extent(maybe, &StencilRow::w) + 1, extent(maybe, &StencilRow::dy) + 1,
                               extent(maybe, &StencilRow::dz) + 1};
  for (int i = 0; i < 3; ++i) d->origin[i] = origin_[i] - pad[i];
  const std::int64_t nx = occupied_.nx + 2 * pad[0], ny = occupied_.ny + 2 * pad[1],
                     nz = occupied_.nz + 2 * pad[2];
  d->maybe.resize(nx, ny, nz);
  d->sure.resize(nx, ny, nz);
  const std::int64_t sizes[3] = {nx, ny, nz};
  for (int i = 0; i < 3; ++i) {
    d->origin_d[i] = static_cast<double>(d->origin[i]);
    d->size_d[i] = static_cast<double>(sizes[i]);
  }
  const std::int64_t wpr = d->maybe.words_per_row;
  std::vector<std::uint64_t> scratch;

  auto dilate = [&](const std::vector<StencilRow>& stencil, CellBits& out) {
    // The occupied rows moved into the padded x frame and dilated along x, once per width used.
    std::vector<std::int64_t> widths;
    for (const auto& r : stencil) widths.push_back(r.w);
    std::sort(widths.begin(), widths.end());
    widths.erase(std::unique(widths.begin(), widths.end()), widths.end());
    const std::size_t rows = static_cast<std::size_t>(occupied_.ny * occupied_.nz);
    std::vector<std::vector<std::uint64_t>> by_width(
        widths.size(), std::vector<std::uint64_t>(rows * static_cast<std::size_t>(wpr)));
    std::vector<std::uint64_t> unshifted(static_cast<std::size_t>(wpr)), shifted;
    for (std::int64_t z = 0; z < occupied_.nz; ++z)
      for (std::int64_t y = 0; y < occupied_.ny; ++y) {
        const std::size_t src = occupied_.row(y, z), row = static_cast<std::size_t>(z * occupied_.ny + y);
        std::fill(unshifted.begin(), unshifted.end(), 0);
        std::copy_n(occupied_.words.begin() + static_cast<std::ptrdiff_t>(src), occupied_.words_per_row,
                    unshifted.begin());
        shifted = unshifted;
        if (pad[0] > 0) shiftUp(unshifted.data(), shifted.data(), wpr, pad[0]);
        for (std::size_t k = 0; k < widths.size(); ++k) {
          std::uint64_t* dst = by_width[k].data() + row * static_cast<std::size_t>(wpr);
          std::copy(shifted.begin(), shifted.end(), dst);
          dilateRow(dst, wpr, widths[k], scratch);
        }
      }
    for (const auto& r : stencil) {
      const std::size_t k =
          static_cast<std::size_t>(std::lower_bound(widths.begin(), widths.end(), r.w) - widths.begin());
      for (std::int64_t z = 0; z < occupied_.nz; ++z)
        for (std::int64_t y = 0; y < occupied_.ny; ++y) {
          const std::int64_t oy = y + pad[1] + r.dy, oz = z + pad[2] + r.dz;
          if (oy < 0 || oy >= ny || oz < 0 || oz >= nz) continue;
          const std::uint64_t* src = by_width[k].data() + static_cast<std::size_t>(z * occupied_.ny + y) *
                                                              static_cast<std::size_t>(wpr);
          std::uint64_t* dst = out.words.data() + out.row(oy, oz);
          for (std::int64_t i = 0; i < wpr; ++i) dst[i] |= src[i];
        }
    }
  };
  dilate(maybe, d->maybe);
  dilate(sure, d->sure);
  computeClearRadius(*d);
  dilations_.push_back(std::move(d));
  // Published after it is complete: a reader that sees the count sees the entry (release).
  if (const std::size_t count = published_count_.load(std::memory_order_relaxed); count < kPublished) {
    published_[count].store(dilations_.back().get(), std::memory_order_relaxed);
    published_count_.store(count + 1, std::memory_order_release);
  }
  return *dilations_.back();
}

bool VoxelCollider::clipToGrid(const std::int64_t lo_key[3], const std::int64_t hi_key[3], std::int64_t lo[3],
                               std::int64_t hi[3]) const {
  const std::int64_t n[3] = {occupied_.nx, occupied_.ny, occupied_.nz};
  for (int i = 0; i < 3; ++i) {
    lo[i] = std::max<std::int64_t>(lo_key[i] - origin_[i], 0);
    hi[i] = std::min<std::int64_t>(hi_key[i] - origin_[i], n[i] - 1);
    if (lo[i] > hi[i]) return false;
  }
  return true;
}

template <class Hit>
bool VoxelCollider::anyOccupiedIn(const std::int64_t lo_key[3], const std::int64_t hi_key[3],
                                  const Hit& hit) const {
  std::int64_t lo[3], hi[3];
  if (!clipToGrid(lo_key, hi_key, lo, hi)) return false;
  for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      const std::uint64_t* row = occupied_.words.data() + occupied_.row(y, z);
      for (std::int64_t w = lo[0] >> 6; w <= hi[0] >> 6; ++w) {
        std::uint64_t bits = row[w];
        if (w == lo[0] >> 6) bits &= ~std::uint64_t{0} << (lo[0] & 63);
        if (w == hi[0] >> 6 && (hi[0] & 63) != 63) bits &= (std::uint64_t{1} << ((hi[0] & 63) + 1)) - 1;
        while (bits != 0) {
          const std::int64_t x = w * 64 + __builtin_ctzll(bits);
          bits &= bits - 1;
          const Vec3 centre((static_cast<double>(origin_[0] + x) + 0.5) * res_,
                            (static_cast<double>(origin_[1] + y) + 0.5) * res_,
                            (static_cast<double>(origin_[2] + z) + 0.5) * res_);
          if (hit(centre)) return true;
        }
      }
    }
  return false;
}

bool VoxelCollider::exactPointHit(const Vec3& p, const RobotBody& body) const {
  const double half = 0.5 * res_;
  const Vec3 reach = reachOf(body, half);
  std::int64_t lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    lo[i] = floorKey((p[i] - reach[i]) * inv_res_);
    hi[i] = floorKey((p[i] + reach[i]) * inv_res_);
  }
  if (body.shape == RobotBody::Shape::Sphere) return sphereHitsOccupied(p, body.radius_m, lo, hi);
  const Vec3 hb = 0.5 * body.size_m;
  return anyOccupiedIn(lo, hi, [&](const Vec3& c) { return maps::boxHitsVoxel(p, hb, c, half); });
}

bool VoxelCollider::sphereHitsOccupied(const Vec3& p, double r, const std::int64_t lo_key[3],
                                       const std::int64_t hi_key[3]) const {
  // As anyOccupiedIn with sphereHitsVoxel, but rows (y, z) whose gap to p alone exceeds r are
  // skipped before their bits are read (the corners of the reach box: about a fifth of its
  // rows). The skip carries 1e-9 cell² of slack, so it only narrows the search: every
  // candidate is still decided by the exact sphereHitsVoxel.
  const double half = 0.5 * res_, r2 = r * r, slack2 = 1e-9 * res_ * res_;
  std::int64_t lo[3], hi[3];
  if (!clipToGrid(lo_key, hi_key, lo, hi)) return false;
  auto centreOf = [&](std::int64_t k, int axis) {
    return (static_cast<double>(origin_[axis] + k) + 0.5) * res_;
  };
  auto gap = [&](double q, double c) { return std::max(0.0, std::abs(q - c) - half); };
  const std::int64_t w0 = lo[0] >> 6, w1 = hi[0] >> 6;
  const std::uint64_t first_mask = ~std::uint64_t{0} << (lo[0] & 63);
  const std::uint64_t last_mask =
      (hi[0] & 63) == 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << ((hi[0] & 63) + 1)) - 1;
  for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
    const double cz = centreOf(z, 2), gz = gap(p.z(), cz), rz = r2 - gz * gz;
    if (rz < -slack2) continue;
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      const double cy = centreOf(y, 1), gy = gap(p.y(), cy);
      if (rz - gy * gy < -slack2) continue;
      const std::uint64_t* row = occupied_.words.data() + occupied_.row(y, z);
      for (std::int64_t w = w0; w <= w1; ++w) {
        std::uint64_t bits = row[w];
        if (w == w0) bits &= first_mask;
        if (w == w1) bits &= last_mask;
        while (bits != 0) {
          const std::int64_t x = w * 64 + __builtin_ctzll(bits);
          bits &= bits - 1;
          if (maps::sphereHitsVoxel(p, r, Vec3(centreOf(x, 0), cy, cz), half)) return true;
        }
      }
    }
  }
  return false;
}

bool VoxelCollider::exactSegmentHit(const Vec3& a, const Vec3& b, const RobotBody& body) const {
  const double half = 0.5 * res_;
  const Vec3 reach = reachOf(body, half);
  std::int64_t lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    lo[i] = floorKey((std::min(a[i], b[i]) - reach[i]) * inv_res_);
    hi[i] = floorKey((std::max(a[i], b[i]) + reach[i]) * inv_res_);
  }
  if (body.shape == RobotBody::Shape::Sphere)
    return anyOccupiedIn(lo, hi,
                         [&](const Vec3& c) { return maps::capsuleHitsVoxel(a, b, body.radius_m, c, half); });
  // A box moving without rotation sweeps onto a voxel iff its centre's segment meets the voxel
  // grown by the box's half extents (Minkowski sum of two boxes is a box).
  const Vec3 grow = 0.5 * body.size_m + Vec3::Constant(half);
  return anyOccupiedIn(
      lo, hi, [&](const Vec3& c) { return maps::sqDistSegmentAabb(a, b, c - grow, c + grow) <= 0.0; });
}

std::optional<VoxelCollider::Distance> VoxelCollider::distanceTo(const Vec3& p, const Vec3& half) const {
  if (!p.allFinite() || !(p.array().abs() * inv_res_ < kKeyLimit).all()) return std::nullopt;
  const double h = 0.5 * res_;
  const Vec3 grow = half + Vec3::Constant(h);  // the voxel seen from p: half + h a side
  const std::int64_t n[3] = {occupied_.nx, occupied_.ny, occupied_.nz};
  std::int64_t key[3], reach[3];
  for (int i = 0; i < 3; ++i) {
    key[i] = static_cast<std::int64_t>(std::floor(p[i] * inv_res_));
    reach[i] = static_cast<std::int64_t>(std::ceil(half[i] * inv_res_));
  }
  auto centreOf = [&](int axis, std::int64_t cell) {  // grid cell -> world centre on that axis
    return (static_cast<double>(origin_[axis] + cell) + 0.5) * res_;
  };
  auto gapOn = [&](int axis, std::int64_t cell) {
    return std::max(std::abs(p[axis] - centreOf(axis, cell)) - grow[axis], 0.0);
  };
  Distance best;
  double best2 = std::numeric_limits<double>::infinity();
  auto consider = [&](std::int64_t x, std::int64_t y, std::int64_t z, double gyz2) {
    const double gx = gapOn(0, x), g2 = gx * gx + gyz2;
    if (g2 >= best2) return;
    best2 = g2;
    const Vec3 c(centreOf(0, x), centreOf(1, y), centreOf(2, z));
    best.closest = p.cwiseMax(c - Vec3::Constant(h)).cwiseMin(c + Vec3::Constant(h));
  };
  // The cube of radius r cells beyond the box's own reach, row by row. For a fixed row the gap
  // only grows with the x distance, so only the nearest occupied voxel on each side of p's
  // column can be closest, and a row whose y/z gap alone is no better is skipped.
  auto scan = [&](std::int64_t r) {
    std::int64_t lo[3], hi[3];
    bool whole = true;
    for (int i = 0; i < 3; ++i) {
      const std::int64_t l = key[i] - reach[i] - r - origin_[i], u = key[i] + reach[i] + r - origin_[i];
      whole = whole && l <= 0 && u >= n[i] - 1;
      lo[i] = std::max<std::int64_t>(l, 0);
      hi[i] = std::min<std::int64_t>(u, n[i] - 1);
      if (lo[i] > hi[i]) return whole;
    }
    const std::int64_t kx = std::clamp<std::int64_t>(key[0] - origin_[0], lo[0], hi[0]);
    auto scanRow = [&](std::int64_t y, std::int64_t z, double gyz2) {
      const std::uint64_t* row = occupied_.words.data() + occupied_.row(y, z);
      // Nearest set bit at or right of kx, within hi[0].
      for (std::int64_t w = kx >> 6; w <= hi[0] >> 6; ++w) {
        std::uint64_t bits = row[w];
        if (w == kx >> 6) bits &= ~std::uint64_t{0} << (kx & 63);
        if (bits == 0) continue;
        const std::int64_t x = w * 64 + __builtin_ctzll(bits);
        if (x <= hi[0]) consider(x, y, z, gyz2);
        break;
      }
      // Nearest set bit left of kx, within lo[0].
      for (std::int64_t w = (kx - 1) >> 6; kx > lo[0] && w >= lo[0] >> 6; --w) {
        std::uint64_t bits = row[w];
        if (w == (kx - 1) >> 6 && ((kx - 1) & 63) != 63)
          bits &= (std::uint64_t{1} << (((kx - 1) & 63) + 1)) - 1;
        if (bits == 0) continue;
        const std::int64_t x = w * 64 + 63 - __builtin_clzll(bits);
        if (x >= lo[0]) consider(x, y, z, gyz2);
        break;
      }
    };
    // Rows outwards from p's row in z and in y, each direction stopping at the first row whose
    // own gap is no better than the best found (the gap only grows further out).
    const std::int64_t kz = std::clamp<std::int64_t>(key[2] - origin_[2], lo[2], hi[2]);
    const std::int64_t ky = std::clamp<std::int64_t>(key[1] - origin_[1], lo[1], hi[1]);
    auto scanPlane = [&](std::int64_t z) {
      const double gz = gapOn(2, z), gz2 = gz * gz;
      if (gz2 >= best2) return false;
      for (std::int64_t y = ky; y <= hi[1]; ++y) {
        const double gy = gapOn(1, y), gyz2 = gy * gy + gz2;
        if (gyz2 >= best2) break;
        scanRow(y, z, gyz2);
      }
      for (std::int64_t y = ky - 1; y >= lo[1]; --y) {
        const double gy = gapOn(1, y), gyz2 = gy * gy + gz2;
        if (gyz2 >= best2) break;
        scanRow(y, z, gyz2);
      }
      return true;
    };
    for (std::int64_t z = kz; z <= hi[2] && scanPlane(z); ++z) {
    }
    for (std::int64_t z = kz - 1; z >= lo[2] && scanPlane(z); --z) {
    }
    return whole;
  };
  // Doubling cubes until a voxel is found; then one cube out to the gap found settles it: a
  // voxel outside the cube of radius R is at least R voxels from the box. The first radius comes
  // from the point body's clear-radius map when p lies on it: its nearest "maybe" cell is k
  // cells away (L∞) and touches an occupied one, so a cube of k + 1 cells holds a voxel.
  std::int64_t r = 1;
  if (const Dilation& point = dilationFor(RobotBody::sphere(0.0)); !point.clear_radius.empty()) {
    std::int64_t c[3];
    bool on_map = true;
    const std::int64_t m[3] = {point.maybe.nx, point.maybe.ny, point.maybe.nz};
    for (int i = 0; i < 3 && on_map; ++i) {
      c[i] = key[i] - point.origin[i];
      on_map = c[i] >= 0 && c[i] < m[i];
    }
    if (on_map) r = std::max<std::int64_t>(1, point.clear_radius[point.index(c[0], c[1], c[2])] + 1);
  }
  for (;; r *= 2) {
    const bool whole = scan(r);
    if (best2 < std::numeric_limits<double>::infinity()) break;
    if (whole) return std::nullopt;  // (an empty grid: build() never makes one)
  }
  best.gap = std::sqrt(best2);
  const std::int64_t needed = static_cast<std::int64_t>(std::floor(best.gap * inv_res_)) + 1;
  if (needed > r) {
    scan(needed);
    best.gap = std::sqrt(best2);
  }
  if (best.gap == 0.0) {
    // Overlapping: the deepest overlap over every voxel that meets the box.
    std::int64_t lo[3], hi[3];
    for (int i = 0; i < 3; ++i) {
      lo[i] = key[i] - reach[i] - 1;
      hi[i] = key[i] + reach[i] + 1;
    }
    anyOccupiedIn(lo, hi, [&](const Vec3& c) {
      const Vec3 offset = (p - c).cwiseAbs();
      if ((offset.array() < grow.array()).all())
        best.depth = std::max(best.depth, (grow - offset).minCoeff());
      return false;
    });
  }
  return best;
}

BodyOccupancyGrid VoxelCollider::occupancyGrid(const RobotBody& body) const {
  const Dilation& d = dilationFor(body);
  BodyOccupancyGrid g;
  g.resolution_m = res_;
  for (int i = 0; i < 3; ++i) g.origin_m[i] = static_cast<double>(d.origin[i]) * res_;
  g.size[0] = d.maybe.nx;
  g.size[1] = d.maybe.ny;
  g.size[2] = d.maybe.nz;
  g.words_per_row = d.maybe.words_per_row;
  g.maybe = d.maybe.words.data();
  g.sure = d.sure.words.data();
  return g;
}

bool VoxelCollider::isFree(const Vec3& p, const RobotBody& body) const {
  if (!p.allFinite()) return false;
  const Dilation* found = publishedFor(body);  // inlined: the hot path makes no call
  const Dilation& d = found ? *found : dilationFor(body);
  // Cell coordinates relative to the grid, as doubles: outside the grid is free, decided before
  // the integer conversion (a far coordinate never overflows it), and inside, u >= 0, so
  // truncation is the floor. Subtracting the origin before the floor, not after, can move a
  // point within one rounding step of a cell face (< 1e-9 of a cell here) across it: within the
  // kMargin_m slack of `maybe` and the 1 nm bound of docs/collision.md.
  std::int64_t k[3];
  for (int i = 0; i < 3; ++i) {
    const double u = p[i] * inv_res_ - d.origin_d[i];
    if (!(u >= 0.0 && u < d.size_d[i])) return true;  // no centre here reaches a voxel
    k[i] = static_cast<std::int64_t>(u);
  }
  // maybe and sure share one layout: one word index for both.
  const std::size_t word = d.maybe.row(k[1], k[2]) + static_cast<std::size_t>(k[0] >> 6);
  const std::uint64_t bit = std::uint64_t{1} << (k[0] & 63);
  if (!(d.maybe.words[word] & bit)) return true;
  if (d.sure.words[word] & bit) return false;
  return !exactPointHit(p, body);
}

bool VoxelCollider::cellClear(const Vec3& p, const RobotBody& body) const {
  if (!p.allFinite()) return false;
  const Dilation* found = publishedFor(body);
  const Dilation& d = found ? *found : dilationFor(body);
  std::int64_t k[3];
  for (int i = 0; i < 3; ++i) {  // as isFree
    const double u = p[i] * inv_res_ - d.origin_d[i];
    if (!(u >= 0.0 && u < d.size_d[i])) return true;
    k[i] = static_cast<std::int64_t>(u);
  }
  return !d.maybe.get(k[0], k[1], k[2]);
}

bool VoxelCollider::isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  const Dilation* found = publishedFor(body);  // inlined, as in isFree
  const Dilation& d = found ? *found : dilationFor(body);
  const std::int64_t n[3] = {d.maybe.nx, d.maybe.ny, d.maybe.nz};
  // Short segments (most of a planner's rewiring checks) by one lookup: from a in a sure cell
  // the segment is blocked; if b lies within the clear cube round a's cell, so does the whole
  // segment (the cube is convex).
  if ((a.array().abs() * inv_res_ < kKeyLimit).all()) {
    std::int64_t k[3];
    bool inside = true;
    for (int i = 0; i < 3 && inside; ++i) {
      k[i] = floorKey(a[i] * inv_res_) - d.origin[i];
      inside = k[i] >= 0 && k[i] < n[i];
    }
    if (inside) {
      if (d.sure.get(k[0], k[1], k[2])) return false;
      if (!d.clear_radius.empty()) {
        const std::uint8_t r = d.clear_radius[d.index(k[0], k[1], k[2])];
        if (r >= 2 && (b - a).cwiseAbs().maxCoeff() * inv_res_ <= static_cast<double>(r - 1)) return true;
      }
    }
  }
  // Clip to the dilated grid's box in world coordinates first: outside it no centre reaches a
  // voxel, and cell coordinates of a far endpoint (1e300 m) would carry no precision.
  double t0 = 0.0, t1 = 1.0;
  const Vec3 ab = b - a;
  for (int i = 0; i < 3; ++i) {
    const double lo = static_cast<double>(d.origin[i]) * res_,
                 hi = static_cast<double>(d.origin[i] + n[i]) * res_;
    if (ab[i] == 0.0) {
      if (a[i] < lo || a[i] > hi) return true;
      continue;
    }
    double ta = (lo - a[i]) / ab[i], tb = (hi - a[i]) / ab[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return true;
  const Vec3 ca = a + t0 * ab, cb = a + t1 * ab;  // the clipped segment, walked over [0, 1]
  // u(t) = the point ca + t (cb - ca) in cell units of the dilated grid.
  Vec3 u0, du;
  for (int i = 0; i < 3; ++i) {
    u0[i] = ca[i] * inv_res_ - static_cast<double>(d.origin[i]);
    du[i] = cb[i] * inv_res_ - static_cast<double>(d.origin[i]) - u0[i];
  }
  t0 = 0.0;
  t1 = 1.0;
  // 3D DDA (Amanatides–Woo): every cell the clipped segment passes through, in order. Band
  // cells (maybe, not sure) are gathered into runs; a sure cell ends the walk at once. From a
  // cell whose clear radius is k >= 2 the walk jumps: every point within k - 1 cells (L∞) of a
  // point of the cell lies in clear cells, so the segment may advance that far at once.
  std::int64_t cell[3], step[3];
  double t_max[3], t_delta[3];
  double max_du = 0.0;
  for (int i = 0; i < 3; ++i) max_du = std::max(max_du, std::abs(du[i]));
  const bool jumps = !d.clear_radius.empty() && max_du > 0.0;
  auto start = [&](double t) {  // (re)starts the walk at parameter t
    for (int i = 0; i < 3; ++i) {
      const double u = u0[i] + t * du[i];
      cell[i] = std::clamp<std::int64_t>(floorKey(u), 0, n[i] - 1);
      if (du[i] > 0.0) {
        step[i] = 1;
        t_delta[i] = 1.0 / du[i];
        t_max[i] = t + (static_cast<double>(cell[i] + 1) - u) / du[i];
      } else if (du[i] < 0.0) {
        step[i] = -1;
        t_delta[i] = -1.0 / du[i];
        t_max[i] = t + (static_cast<double>(cell[i]) - u) / du[i];
      } else {
        step[i] = 0;
        t_delta[i] = kInf;
        t_max[i] = kInf;
      }
    }
  };
  start(t0);
  // A run of band cells is tested as soon as it ends (in order along the segment, no storage).
  const Vec3 cab = cb - ca;
  bool in_run = false;
  double run_in = t0, run_out = t0, t_enter = t0;
  // Each iteration leaves a cell or jumps at least one cell along the longest axis.
  const std::int64_t max_steps = 2 * (n[0] + n[1] + n[2]) + 8;
  std::int64_t steps = 0;
  for (; steps < max_steps; ++steps) {
    if (jumps) {
      const std::uint8_t k = d.clear_radius[d.index(cell[0], cell[1], cell[2])];
      if (k >= 2) {
        const double t_jump = t_enter + static_cast<double>(k - 1) / max_du;
        if (t_jump >= t1) break;
        t_enter = t_jump;
        start(t_jump);
        continue;
      }
    }
    const int axis = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    const double t_exit = std::min(t_max[axis], t1);
    if (d.maybe.get(cell[0], cell[1], cell[2])) {
      if (d.sure.get(cell[0], cell[1], cell[2])) return false;
      if (!in_run) run_in = t_enter;
      run_out = t_exit;
      in_run = true;
    } else if (in_run) {
      if (exactSegmentHit(ca + run_in * cab, ca + run_out * cab, body)) return false;
      in_run = false;
    }
    if (t_max[axis] > t1) break;
    t_enter = t_max[axis];
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= n[axis]) break;
    t_max[axis] += t_delta[axis];
  }
  if (steps == max_steps) return !exactSegmentHit(ca, cb, body);  // cannot happen; stay exact
  return !(in_run && exactSegmentHit(ca + run_in * cab, ca + run_out * cab, body));
}

}  // namespace mavplan::detail
