// mavplan::RTreeMap: the paper's instance map. Each insert turns the (already merged, cropped
// and downsampled) cloud into its set of occupied voxels and bulk-loads a Boost.Geometry
// R-tree of their voxel boxes; that tree, never modified again, is the snapshot.
#include "../map_common/voxel_query_base.hpp"

#include <mavplan/latest_slot.hpp>
#include <mavplan/map.hpp>
#include <mavplan/plugin.hpp>

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <vector>

namespace mavplan {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using BPoint = bg::model::point<double, 3, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;
// Values are the voxel boxes, so rtree `nearest` (point-to-box distance) finds the nearest
// voxel surface directly. Quadratic split, 16 per node: the packing constructor ignores the
// split algorithm, and incremental insertion (bulk_load: false) uses it (see README).
using Tree = bgi::rtree<BBox, bgi::quadratic<16>>;

BPoint toB(const Vec3& v) { return BPoint(v.x(), v.y(), v.z()); }
Vec3 toV(const BPoint& p) { return Vec3(bg::get<0>(p), bg::get<1>(p), bg::get<2>(p)); }
Vec3 centreOf(const BBox& b) { return 0.5 * (toV(b.min_corner()) + toV(b.max_corner())); }

// Discards what a query writes: predicates do the work, and the flag carries the answer.
struct Discard {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  Discard& operator*() { return *this; }
  Discard& operator++() { return *this; }
  Discard operator++(int) { return *this; }
  template <class T>
  Discard& operator=(const T&) {
    return *this;
  }
};

// Hands each value a query writes to `f`.
template <class F>
struct FirstOf {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  explicit FirstOf(F f) : f_(std::move(f)) {}
  FirstOf& operator*() { return *this; }
  FirstOf& operator++() { return *this; }
  FirstOf operator++(int) { return *this; }
  FirstOf& operator=(const BBox& v) {
    f_(v);
    return *this;
  }
  F f_;
};

class RTreeSnapshot final : public maps::VoxelQueryBase<RTreeSnapshot> {
 public:
  RTreeSnapshot(double resolution_m, Tree tree) : VoxelQueryBase(resolution_m), tree_(std::move(tree)) {}

  template <class F>
  bool anyVoxel(const Vec3& lo, const Vec3& hi, F&& hit) const {
    bool found = false;
    // rtree::query cannot stop early, but the box is a few voxels wide, so it visits a few
    // nodes; the flag skips the exact test once one voxel was hit.
    tree_.query(bgi::intersects(BBox(toB(lo), toB(hi))) && bgi::satisfies([&](const BBox& v) {
                  if (!found && hit(centreOf(v))) found = true;
                  return false;
                }),
                Discard());
    return found;
  }

  template <class F>
  void forEachVoxel(const Vec3& lo, const Vec3& hi, F&& f) const {
    tree_.query(bgi::intersects(BBox(toB(lo), toB(hi))) && bgi::satisfies([&](const BBox& v) {
                  f(centreOf(v));
                  return false;
                }),
                Discard());
  }

  // The voxel box nearest to p (exact: boxes are the values), then the closest point on it.
  std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const override {
    if (tree_.empty() || !p.allFinite()) return std::nullopt;
    std::optional<NearestObstacle> best;
    tree_.query(bgi::nearest(toB(p), 1),
                FirstOf([&](const BBox& v) { best = closestOnVoxel(p, centreOf(v)); }));
    return best;
  }

  std::size_t size() const { return tree_.size(); }

 private:
  Tree tree_;
};

class RTreeMap final : public ObstacleMap {
 public:
  RTreeMap(double resolution_m, bool bulk_load)
      : grid_(resolution_m),
        bulk_load_(bulk_load),
        slot_(std::make_shared<RTreeSnapshot>(resolution_m, Tree())) {}

  void insert(const PointCloud& cloud, const Pose& /*sensor_pose*/) override {
    // Voxel keys packed 21 bits per axis (±2^20 voxels: ±209 km at 0.2 m); sorting dedupes.
    constexpr std::int64_t kLimit = (std::int64_t{1} << 20) - 1;
    keys_.clear();
    keys_.reserve(cloud.points.size());
    for (const Eigen::Vector3f& q : cloud.points) {
      if (!q.allFinite()) continue;  // NaN/Inf: never an obstacle, never a crash
      std::uint64_t packed = 0;
      bool in_range = true;
      for (int i = 0; i < 3; ++i) {
        // Range-checked in double: converting a huge value to an integer is undefined.
        const double kd = std::floor(q[i] * grid_.inv_res);
        if (!(std::abs(kd) <= static_cast<double>(kLimit))) {
          in_range = false;
          break;
        }
        packed = (packed << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(kd) + kLimit);
      }
      if (in_range) keys_.push_back(packed);
    }
    std::sort(keys_.begin(), keys_.end());
    keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
    std::vector<BBox> voxels;
    voxels.reserve(keys_.size());
    const double h = grid_.half();
    constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
    for (std::uint64_t packed : keys_) {
      const auto axis = [&](int shift) {
        return grid_.centre(static_cast<std::int64_t>((packed >> shift) & kMask) - kLimit);
      };
      const double x = axis(42), y = axis(21), z = axis(0);
      voxels.emplace_back(BPoint(x - h, y - h, z - h), BPoint(x + h, y + h, z + h));
    }
    Tree tree;
    if (bulk_load_) {
      tree = Tree(voxels.begin(), voxels.end());  // packing (STR-like) construction
    } else {
      for (const BBox& v : voxels) tree.insert(v);
    }
    slot_.put(std::make_shared<RTreeSnapshot>(grid_.res, std::move(tree)));
  }

  ObstacleQueryPtr snapshot() const override { return slot_.latest().value_or(nullptr); }

 private:
  maps::VoxelGrid grid_;
  bool bulk_load_;
  std::vector<std::uint64_t> keys_;                        // writer-only scratch, kept to avoid reallocating
  LatestSlot<std::shared_ptr<const RTreeSnapshot>> slot_;  // the published snapshot (latest_slot.hpp)
};

std::vector<ParamSpec> params() {
  return {
      {"resolution_m",
       ParamType::Double,
       "0.2",
       "m",
       "voxel edge length; a voxel holding any point is occupied",
       0.001,
       100.0,
       {}},
      {"bulk_load",
       ParamType::Bool,
       "true",
       "",
       "build each tree with the packing constructor (true) or by inserting voxel by voxel (false)",
       std::nullopt,
       std::nullopt,
       {}},
  };
}

}  // namespace

// Inside the namespace so the factory names its types plainly (the entry points are extern "C").
MAVPLAN_PLUGIN("R-tree instance map",
               mapClass("mavplan::RTreeMap",
                        "The paper's instance map: an R-tree of the occupied voxels of the latest cloud",
                        params(), [](const ParamValues& values) -> std::unique_ptr<ObstacleMap> {
                          return std::make_unique<RTreeMap>(values.getDouble("resolution_m"),
                                                            values.getBool("bulk_load"));
                        }))

}  // namespace mavplan
