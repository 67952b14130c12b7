// mavplan::RingBufferMap: a dense 3D circular voxel buffer of N^3 voxels that moves with the
// vehicle (the "3D circular buffer" the paper compares against). A voxel with global key g
// lives in slot g mod N on each axis, so re-centring never moves data: only the slabs that
// scroll out are cleared. Each insert marks hit voxels and clears free space along every ray
// (Amanatides-Woo 3D DDA); occupancy is OctoMap-style clamped log-odds.
//
// Snapshot: the writer keeps the occupancy as a bitset (N^3 / 8 bytes: 32 KiB at 64^3) next to
// the log-odds, and copies that bitset into a new immutable snapshot after each insert.
#include "../map_common/occupancy_params.hpp"
#include "../map_common/voxel_query_base.hpp"

#include <mavplan/latest_slot.hpp>
#include <mavplan/map.hpp>
#include <mavplan/plugin.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace mavplan {

namespace {

using Key = std::array<std::int64_t, 3>;

// Slot and bit layout shared by the writer and the snapshots. Voxels are stored in 4x4x4
// blocks, one 64-bit word of the occupancy bitset per block, so a search can skip an empty
// block with one word test (nearestObstacle). N must be a multiple of 4.
struct RingLayout {
  std::int64_t n = 64;
  std::int64_t slot1(std::int64_t g) const {
    const std::int64_t m = g % n;
    return m < 0 ? m + n : m;
  }
  std::size_t indexFromSlots(std::int64_t x, std::int64_t y, std::int64_t z) const {
    const std::int64_t nb = n / 4;
    const std::int64_t word = ((x >> 2) * nb + (y >> 2)) * nb + (z >> 2);
    return static_cast<std::size_t>(word * 64 + ((x & 3) * 4 + (y & 3)) * 4 + (z & 3));
  }
  std::size_t index(const Key& g) const { return indexFromSlots(slot1(g[0]), slot1(g[1]), slot1(g[2])); }
  // Slots of bit `bit` of block word `word`.
  std::array<std::int64_t, 3> slotsOf(std::size_t word, int bit) const {
    const std::int64_t nb = n / 4, w = static_cast<std::int64_t>(word);
    return {(w / (nb * nb)) * 4 + bit / 16, ((w / nb) % nb) * 4 + (bit / 4) % 4, (w % nb) * 4 + bit % 4};
  }
  std::size_t voxels() const { return static_cast<std::size_t>(n * n * n); }
  std::size_t words() const { return voxels() / 64; }
};

std::int64_t floorDiv4(std::int64_t v) { return v >= 0 ? v / 4 : -((-v + 3) / 4); }

bool testBit(const std::vector<std::uint64_t>& bits, std::size_t i) {
  return (bits[i >> 6] >> (i & 63)) & 1u;
}

constexpr double kHuge = 1e300;

class RingSnapshot final : public maps::VoxelQueryBase<RingSnapshot> {
 public:
  RingSnapshot(double resolution_m, RingLayout layout, Key origin, std::vector<std::uint64_t> bits,
               std::size_t occupied)
      : VoxelQueryBase(resolution_m),
        layout_(layout),
        origin_(origin),
        bits_(std::move(bits)),
        occupied_(occupied) {}

  template <class F>
  bool anyVoxel(const Vec3& lo, const Vec3& hi, F&& hit) const {
    return visit(lo, hi, [&](const Vec3& c) { return hit(c); });
  }

  template <class F>
  void forEachVoxel(const Vec3& lo, const Vec3& hi, F&& f) const {
    visit(lo, hi, [&](const Vec3& c) {
      f(c);
      return false;
    });
  }

  // Chebyshev shells of voxels around p's voxel, nearest first. Every voxel of shell k is at
  // least (k - 1) voxels from p, so the search stops once that bound passes the best found.
  std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const override {
    if (occupied_ == 0 || !p.allFinite()) return std::nullopt;
    NearestObstacle best{p, std::numeric_limits<double>::infinity()};
    if (!((p.cwiseAbs().array() * grid().inv_res) < 1e15).all()) {
      // So far away that its key would overflow: compare against every occupied voxel.
      forEachVoxel(Vec3::Constant(-kHuge), Vec3::Constant(kHuge), [&](const Vec3& c) {
        const NearestObstacle n = closestOnVoxel(p, c);
        if (n.distance_m < best.distance_m) best = n;
      });
      return best;
    }
    // Chebyshev shells of 4x4x4 blocks around p's block; a block of shell k is at least
    // (k - 1) blocks from p, so the search stops once that bound passes the best found.
    const Key q = keyOf(p);
    Key qb, lo_b, hi_b;
    std::int64_t k_first = 0, k_last = 0;
    for (int i = 0; i < 3; ++i) {
      qb[i] = floorDiv4(q[i]);
      lo_b[i] = floorDiv4(origin_[i]);
      hi_b[i] = floorDiv4(origin_[i] + layout_.n - 1);
      k_first = std::max(k_first, std::max(lo_b[i] - qb[i], qb[i] - hi_b[i]));
      k_last = std::max(k_last, std::max(qb[i] - lo_b[i], hi_b[i] - qb[i]));
    }
    const std::int64_t nb = layout_.n / 4;
    for (std::int64_t k = k_first; k <= k_last; ++k) {
      if (static_cast<double>(k - 1) * 4.0 * grid().res > best.distance_m) break;
      shell(qb, k, lo_b, hi_b, [&](const Key& b) {
        const auto bs = [&](std::int64_t v) { return ((v % nb) + nb) % nb; };
        const std::size_t word = static_cast<std::size_t>((bs(b[0]) * nb + bs(b[1])) * nb + bs(b[2]));
        // The slot block may also hold voxels of a wrapped-around block; each set bit is mapped
        // back to the one global key inside the buffer, so every voxel is measured correctly.
        for (std::uint64_t w = bits_[word]; w != 0; w &= w - 1) {
          const auto slots = layout_.slotsOf(word, __builtin_ctzll(w));
          Key g;
          for (int i = 0; i < 3; ++i) g[i] = origin_[i] + layout_.slot1(slots[i] - layout_.slot1(origin_[i]));
          const NearestObstacle n = closestOnVoxel(p, centreOf(g));
          if (n.distance_m < best.distance_m) best = n;
        }
      });
    }
    return best;
  }

 private:
  bool inside(const Key& g) const {
    for (int i = 0; i < 3; ++i)
      if (g[i] < origin_[i] || g[i] >= origin_[i] + layout_.n) return false;
    return true;
  }
  bool occupiedAt(const Key& g) const { return inside(g) && testBit(bits_, layout_.index(g)); }
  Key keyOf(const Vec3& p) const { return {grid().key(p.x()), grid().key(p.y()), grid().key(p.z())}; }
  Vec3 centreOf(const Key& g) const {
    return Vec3(grid().centre(g[0]), grid().centre(g[1]), grid().centre(g[2]));
  }

  // Occupied voxels overlapping [lo, hi] (clipped to the buffer); stops when f returns true.
  template <class F>
  bool visit(const Vec3& lo, const Vec3& hi, F&& f) const {
    if (occupied_ == 0) return false;
    Key a, b;
    for (int i = 0; i < 3; ++i) {
      // Clamp in double before converting so huge coordinates cannot overflow the key.
      const double first = std::max(lo[i] * grid().inv_res, static_cast<double>(origin_[i]));
      const double last = std::min(hi[i] * grid().inv_res, static_cast<double>(origin_[i] + layout_.n - 1));
      if (!(first <= last + 1.0)) return false;
      a[i] = static_cast<std::int64_t>(std::floor(first));
      b[i] = std::min(static_cast<std::int64_t>(std::floor(last)), origin_[i] + layout_.n - 1);
      if (a[i] > b[i]) return false;
    }
    Key g;
    for (g[0] = a[0]; g[0] <= b[0]; ++g[0])
      for (g[1] = a[1]; g[1] <= b[1]; ++g[1])
        for (g[2] = a[2]; g[2] <= b[2]; ++g[2])
          if (testBit(bits_, layout_.index(g)) && f(centreOf(g))) return true;
    return false;
  }

  // Calls f for each key at Chebyshev distance exactly k from q within [lo, hi].
  template <class F>
  static void shell(const Key& q, std::int64_t k, const Key& lo_bound, const Key& hi_bound, F&& f) {
    Key lo, hi;
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::max(q[i] - k, lo_bound[i]);
      hi[i] = std::min(q[i] + k, hi_bound[i]);
      if (lo[i] > hi[i]) return;
    }
    Key g;
    for (g[0] = lo[0]; g[0] <= hi[0]; ++g[0])
      for (g[1] = lo[1]; g[1] <= hi[1]; ++g[1]) {
        if (std::abs(g[0] - q[0]) == k || std::abs(g[1] - q[1]) == k) {
          for (g[2] = lo[2]; g[2] <= hi[2]; ++g[2]) f(g);
        } else {
          for (std::int64_t z : {q[2] - k, q[2] + k}) {
            if (z < lo[2] || z > hi[2]) continue;
            g[2] = z;
            f(g);
          }
        }
      }
  }

  RingLayout layout_;
  Key origin_;  // global key of the buffer's lowest corner
  std::vector<std::uint64_t> bits_;
  std::size_t occupied_;
};

struct RingParams {
  double resolution_m = 0.2;
  int size_voxels = 64;
  maps::OccupancyParams occupancy;
  bool clear_free_space = true;
};

float logOdds(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

class RingBufferMap final : public ObstacleMap {
 public:
  explicit RingBufferMap(const RingParams& p)
      : grid_(p.resolution_m),
        clear_(p.clear_free_space),
        hit_(logOdds(p.occupancy.prob_hit)),
        miss_(logOdds(p.occupancy.prob_miss)),
        min_(logOdds(p.occupancy.clamp_min)),
        max_(logOdds(p.occupancy.clamp_max)) {
    if (p.size_voxels % 4 != 0)
      throw std::invalid_argument("mavplan::RingBufferMap: size_voxels must be a multiple of 4, got " +
                                  std::to_string(p.size_voxels));
    layout_.n = p.size_voxels;
    log_odds_.assign(layout_.voxels(), 0.0f);
    stamp_.assign(layout_.voxels(), 0);
    bits_.assign(layout_.words(), 0);
    origin_ = {-layout_.n / 2, -layout_.n / 2, -layout_.n / 2};
    publish();
  }

  void insert(const PointCloud& cloud, const Pose& sensor_pose) override {
    const Vec3 s = sensor_pose.position;
    if (!s.allFinite())
      throw std::invalid_argument("mavplan::RingBufferMap::insert: sensor pose is not finite");
    recentre(keyOf(s));
    // Two stamps per insert: a voxel is updated at most once per cloud, and a hit beats the
    // free-space rays that cross it in the same cloud (as OctoMap's insertPointCloud does).
    const std::uint32_t hit_stamp = next_stamp_ += 2, miss_stamp = hit_stamp + 1;
    for (const Eigen::Vector3f& q : cloud.points) {
      if (!q.allFinite()) continue;
      const Vec3 p = q.cast<double>();
      if (!finiteKey(p)) continue;
      const Key g = keyOf(p);
      if (!inside(g)) continue;
      const std::size_t i = layout_.index(g);
      if (stamp_[i] == hit_stamp) continue;
      stamp_[i] = hit_stamp;
      update(i, hit_);
    }
    if (clear_) {
      for (const Eigen::Vector3f& q : cloud.points)
        if (q.allFinite()) clearRay(s, q.cast<double>(), hit_stamp, miss_stamp);
    }
    publish();
  }

  ObstacleQueryPtr snapshot() const override { return slot_.latest().value_or(nullptr); }

 private:
  Key keyOf(const Vec3& p) const { return {grid_.key(p.x()), grid_.key(p.y()), grid_.key(p.z())}; }
  // Keys beyond ~1e15 voxels would overflow; such points are far outside any buffer anyway.
  bool finiteKey(const Vec3& p) const { return (p.cwiseAbs().array() * grid_.inv_res < 1e15).all(); }
  bool inside(const Key& g) const {
    for (int i = 0; i < 3; ++i)
      if (g[i] < origin_[i] || g[i] >= origin_[i] + layout_.n) return false;
    return true;
  }

  void update(std::size_t i, float delta) {
    const bool was = log_odds_[i] > 0.0f;
    log_odds_[i] = std::clamp(log_odds_[i] + delta, min_, max_);
    const bool now = log_odds_[i] > 0.0f;
    if (was == now) return;
    bits_[i >> 6] ^= std::uint64_t{1} << (i & 63);
    occupied_ += now ? 1 : -1;
  }

  void clearVoxel(std::size_t i) {
    if (log_odds_[i] > 0.0f) {
      bits_[i >> 6] &= ~(std::uint64_t{1} << (i & 63));
      --occupied_;
    }
    log_odds_[i] = 0.0f;
  }

  // Moves the buffer so `centre` is its middle voxel, clearing the slabs that scroll out (they
  // will hold the voxels that scroll in, which are unknown).
  void recentre(const Key& centre) {
    const std::int64_t n = layout_.n;
    for (int axis = 0; axis < 3; ++axis) {
      const std::int64_t next = centre[axis] - n / 2, shift = next - origin_[axis];
      if (shift == 0) continue;
      const std::int64_t count = std::min<std::int64_t>(std::abs(shift), n);
      for (std::int64_t j = 0; j < count; ++j) {
        // Leaving global index: the low end when moving up, the high end when moving down.
        const std::int64_t g = shift > 0 ? origin_[axis] + j : origin_[axis] + n - 1 - j;
        clearSlab(axis, layout_.slot1(g));
      }
      origin_[axis] = next;
    }
  }

  void clearSlab(int axis, std::int64_t slot) {
    const std::int64_t n = layout_.n;
    for (std::int64_t u = 0; u < n; ++u)
      for (std::int64_t v = 0; v < n; ++v) {
        std::int64_t s[3];
        s[axis] = slot;
        s[(axis + 1) % 3] = u;
        s[(axis + 2) % 3] = v;
        clearVoxel(layout_.indexFromSlots(s[0], s[1], s[2]));
      }
  }

  // Amanatides-Woo traversal from the sensor to the point, marking every voxel before the
  // end voxel free; stops when the ray leaves the buffer (the sensor is always inside it).
  void clearRay(const Vec3& o, const Vec3& e, std::uint32_t hit_stamp, std::uint32_t miss_stamp) {
    const Vec3 d = e - o;
    Key cur = keyOf(o);
    const Key end = finiteKey(e) ? keyOf(e) : Key{std::numeric_limits<std::int64_t>::max(), 0, 0};
    std::array<int, 3> step{};
    Vec3 t_max, t_delta;
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0.0) {
        t_max[i] = t_delta[i] = std::numeric_limits<double>::infinity();
        continue;
      }
      step[i] = d[i] > 0.0 ? 1 : -1;
      const double boundary = (static_cast<double>(cur[i]) + (step[i] > 0 ? 1.0 : 0.0)) * grid_.res;
      t_max[i] = (boundary - o[i]) / d[i];
      t_delta[i] = grid_.res / std::abs(d[i]);
    }
    while (cur != end && inside(cur)) {
      const std::size_t i = layout_.index(cur);
      if (stamp_[i] != hit_stamp && stamp_[i] != miss_stamp) {
        stamp_[i] = miss_stamp;
        update(i, miss_);
      }
      int axis = 0;
      if (t_max[1] < t_max[axis]) axis = 1;
      if (t_max[2] < t_max[axis]) axis = 2;
      if (t_max[axis] > 1.0) break;  // reached the end point's voxel (guards rounding)
      cur[axis] += step[axis];
      t_max[axis] += t_delta[axis];
    }
  }

  void publish() { slot_.put(std::make_shared<RingSnapshot>(grid_.res, layout_, origin_, bits_, occupied_)); }

  maps::VoxelGrid grid_;
  RingLayout layout_;
  bool clear_;
  float hit_, miss_, min_, max_;
  Key origin_{};
  std::vector<float> log_odds_;
  std::vector<std::uint32_t> stamp_;  // last insert that touched each voxel (see insert)
  std::vector<std::uint64_t> bits_;   // occupancy: log-odds > 0
  std::size_t occupied_ = 0;
  std::uint32_t next_stamp_ = 0;
  LatestSlot<std::shared_ptr<const RingSnapshot>> slot_;  // the published snapshot (latest_slot.hpp)
};

std::vector<ParamSpec> params() {
  std::vector<ParamSpec> specs{
      {"resolution_m", ParamType::Double, "0.2", "m", "voxel edge length", 0.001, 100.0, {}},
      {"size_voxels",
       ParamType::Int,
       "64",
       "voxels",
       "buffer edge length N, a multiple of 4 (N^3 voxels, centred on the sensor)",
       4.0,
       512.0,
       {}},
      {"clear_free_space",
       ParamType::Bool,
       "true",
       "",
       "clear voxels along each ray (3D DDA)",
       std::nullopt,
       std::nullopt,
       {}},
  };
  for (ParamSpec& spec : maps::occupancyParamSpecs()) specs.push_back(std::move(spec));
  return specs;
}

}  // namespace

// Inside the namespace so the factory names its types plainly (the entry points are extern "C").
MAVPLAN_PLUGIN("Ring-buffer voxel map",
               mapClass("mavplan::RingBufferMap",
                        "Dense 3D circular voxel buffer around the vehicle with ray-cast free-space clearing",
                        params(), [](const ParamValues& v) -> std::unique_ptr<ObstacleMap> {
                          RingParams p;
                          p.resolution_m = v.getDouble("resolution_m");
                          p.size_voxels = static_cast<int>(v.getInt("size_voxels"));
                          p.occupancy = maps::readOccupancyParams(v, "mavplan::RingBufferMap");
                          p.clear_free_space = v.getBool("clear_free_space");
                          return std::make_unique<RingBufferMap>(p);
                        }))

}  // namespace mavplan
