#pragma once
// Grid-speed collision checks against the occupied voxels of one OctoMap tree (internal to
// FclWorld; docs/collision.md, "Voxel worlds").
//
// The occupied voxels are a bitmap. For each robot body a pair of dilated bitmaps is built once
// (on the first query with that body, or prepare()) over cells of the same grid:
//   maybe[c]: some centre in the closed cell c, grown by kMargin_m, puts the body on a voxel;
//   sure[c]:  every centre in cell c puts the body on a voxel.
// isFree reads one bit in open space (!maybe: free) and deep inside obstacles (sure: blocked);
// only cells in the thin band between the two fall back to the exact closed-form body-vs-voxel
// tests (mavplan/voxel_geometry.hpp) against the voxels within reach. A box whose half extents
// are whole voxels has no band at all (its reachable set is a union of cells: maybe = sure).
// isSegmentFree walks the cells the segment crosses (3D DDA over the dilated grid), jumping
// across clear cubes (an L∞ distance map to the nearest maybe cell), and runs the exact tests
// only over band runs. Answers are exact against the voxel boxes, as FCL's are, to within 1 nm
// of contact: "free" is never wrong by more than that, nor "blocked" (docs/collision.md).
#include <mavplan/geometry.hpp>
#include <mavplan/obstacle_query.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace octomap {
class OcTree;
}

namespace mavplan::detail {

// A bitmap over an nx × ny × nz box of grid cells, rows along x packed into 64-bit words.
struct CellBits {
  std::int64_t nx = 0, ny = 0, nz = 0, words_per_row = 0;
  std::vector<std::uint64_t> words;

  void resize(std::int64_t x, std::int64_t y, std::int64_t z);
  std::size_t row(std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((z * ny + y) * words_per_row);
  }
  bool get(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return (words[row(y, z) + static_cast<std::size_t>(x >> 6)] >> (x & 63)) & 1u;
  }
  void set(std::int64_t x, std::int64_t y, std::int64_t z) {
    words[row(y, z) + static_cast<std::size_t>(x >> 6)] |= std::uint64_t{1} << (x & 63);
  }
};

class VoxelCollider {
 public:
  // Cells above this stay with FCL (2^30 cells: 128 MB per bitmap, three bitmaps per body).
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 30;
  // Slack added to `maybe` so floating-point rounding in the cell walk can never skip a cell
  // that matters (a point a hair outside the walked cells is within this of one).
  static constexpr double kMargin_m = 1e-6;

  // The occupied leaves of `tree` (pruned leaves expanded). Null when the tree has no occupied
  // leaf or its bounding box exceeds kMaxCells: the caller keeps FCL for it.
  static std::unique_ptr<VoxelCollider> build(const octomap::OcTree& tree);

  bool isFree(const Vec3& p, const RobotBody& body) const;
  // True when p's cell of `body`'s dilation is clear (not "maybe"): then no centre in the cell
  // puts the body on a voxel, and otherwise some centre within the cell's diagonal (√3 voxels)
  // does. Outside the grid: clear. Non-finite p: not clear.
  bool cellClear(const Vec3& p, const RobotBody& body) const;
  // The slack (in voxels) within which cellClear answers a sphere's isFree: the cell's diagonal
  // plus kMargin_m and rounding, rounded up.
  static constexpr double kBandSlack = 1.75;
  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const;
  // Builds the dilation for `body` now (the first query would otherwise pay for it).
  void prepare(const RobotBody& body) const { dilationFor(body); }
  // The maybe / sure bitmaps of `body` as a grid view (built now if needed); valid while the
  // collider lives (dilations are never freed before it).
  BodyOccupancyGrid occupancyGrid(const RobotBody& body) const;

  // The occupied voxel boxes against an axis-aligned box of half extents `half` centred at p
  // (half = 0: the point p), exactly: the gap to the nearest voxel (0 when one touches or
  // overlaps the box), that voxel's point closest to p, and the deepest overlap (the smallest
  // per-axis push that separates it) over the voxels overlapping the box, 0 if none. Searches
  // cubes of cells round p, doubling, then once more out to the gap found. Nullopt when p is
  // not finite or beyond 1e12 voxels from the origin (the caller asks FCL).
  struct Distance {
    double gap = 0.0;
    Vec3 closest = Vec3::Zero();
    double depth = 0.0;
  };
  std::optional<Distance> distanceTo(const Vec3& p, const Vec3& half) const;

  // The voxel given by the feature transform (the occupied cell whose centre is nearest to the
  // centre of p's cell; built on first use): its gap to the point p is at most kFieldSlack
  // voxels more than the nearest voxel's, since |p - cell centre| <= √3/2 voxel and a box is
  // within √3/2 voxel of its centre (docs/collision.md). Depth is 0. Nullopt when p lies outside
  // the occupied cells' box grown by kFieldPad cells, or that box exceeds kMaxFieldCells: the
  // caller asks distanceTo.
  static constexpr double kFieldSlack = 2.6;  // voxels, 3√3/2 rounded up
  // Cells of field beyond the voxels' box on each side: covers points up to a trigger ball (a
  // metre: 10 voxels of 0.1 m) from a voxel, where the trajectory-aware sampler asks.
  static constexpr std::int64_t kFieldPad = 12;
  static constexpr std::int64_t kMaxFieldCells = std::int64_t{1} << 24;  // 64 MB of field
  std::optional<Distance> roughDistanceTo(const Vec3& p) const;

  double resolution() const { return res_; }
  std::size_t occupiedCount() const { return occupied_count_; }

  struct Dilation;  // the maybe/sure bitmaps of one body (voxel_collider.cpp)
  ~VoxelCollider();

 private:
  VoxelCollider() = default;
  const Dilation& dilationFor(const RobotBody& body) const;
  const Dilation* publishedFor(const RobotBody& body) const;  // lock-free; null if not published
  // The key box [lo_key, hi_key] as cells of `occupied_`, clipped to it; false when empty.
  bool clipToGrid(const std::int64_t lo_key[3], const std::int64_t hi_key[3], std::int64_t lo[3],
                  std::int64_t hi[3]) const;
  // Exact tests against every occupied voxel whose centre key lies in [lo, hi] (clipped).
  template <class Hit>
  bool anyOccupiedIn(const std::int64_t lo[3], const std::int64_t hi[3], const Hit& hit) const;
  bool exactPointHit(const Vec3& p, const RobotBody& body) const;
  bool sphereHitsOccupied(const Vec3& p, double r, const std::int64_t lo_key[3],
                          const std::int64_t hi_key[3]) const;
  bool exactSegmentHit(const Vec3& a, const Vec3& b, const RobotBody& body) const;

  double res_ = 0.1, inv_res_ = 10.0;
  std::int64_t origin_[3] = {0, 0, 0};  // key of cell (0, 0, 0) of `occupied_`
  CellBits occupied_;
  std::size_t occupied_count_ = 0;

  // Dilations are built under the mutex and never freed before the collider. The first
  // kPublished are also published in a fixed array (entry stored, then the count with release),
  // so queries with those bodies find theirs without taking the lock.
  static constexpr std::size_t kPublished = 8;
  mutable std::mutex dilations_mutex_;
  mutable std::vector<std::unique_ptr<Dilation>> dilations_;
  mutable std::array<std::atomic<const Dilation*>, kPublished> published_{};
  mutable std::atomic<std::size_t> published_count_{0};

  // The feature transform of `occupied_`, built once by the first roughDistanceTo.
  mutable std::once_flag field_once_;
  mutable std::vector<std::int32_t> field_;
};

}  // namespace mavplan::detail
