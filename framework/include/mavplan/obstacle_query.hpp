#pragma once
// The read side of every obstacle representation: a static world loaded from a file, or a
// snapshot of a map built from clouds. Implementations are immutable after construction, so
// all methods are const and safe to call from several threads at once.
#include <mavplan/geometry.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace mavplan {

struct NearestObstacle {
  Vec3 point;         // the closest obstacle point found
  double distance_m;  // from the query point to `point`
};

// The occupancy of one robot body on a regular grid, read straight from a backend that keeps it
// (the voxel grid collider of an all-voxel world), so a grid planner tests bits instead of
// calling isFree cell by cell. Cell (x, y, z) is the box origin_m + [x, x + 1) × [y, y + 1) ×
// [z, z + 1) × resolution_m. A cell is
//   clear:   the body placed anywhere in the closed cell touches no obstacle;
//   blocked: the body placed anywhere in the cell touches one;
//   neither: only isFree can say for a given point (a thin band at obstacle borders; none at
//            all for a box whose half extents are whole cells).
// Every cell outside [0, size) is clear. The view stays valid while its ObstacleQuery lives.
struct BodyOccupancyGrid {
  double resolution_m = 0.0;
  Vec3 origin_m = Vec3::Zero();
  std::int64_t size[3] = {0, 0, 0};
  std::int64_t words_per_row = 0;        // each x row is packed into this many 64-bit words
  const std::uint64_t* maybe = nullptr;  // bit set: not clear
  const std::uint64_t* sure = nullptr;   // bit set: blocked

  bool inside(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < size[0] && y < size[1] && z < size[2];
  }
  bool clear(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return !inside(x, y, z) || !bit(maybe, x, y, z);
  }
  bool blocked(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return inside(x, y, z) && bit(sure, x, y, z);
  }

 private:
  bool bit(const std::uint64_t* words, std::int64_t x, std::int64_t y, std::int64_t z) const {
    return (words[(z * size[1] + y) * words_per_row + (x >> 6)] >> (x & 63)) & 1u;
  }
};

class ObstacleQuery {
 public:
  virtual ~ObstacleQuery() = default;

  // True when `body` placed at `position` touches no obstacle.
  virtual bool isFree(const Vec3& position, const RobotBody& body) const = 0;

  // True when `body` moving in a straight line from `a` to `b` touches no obstacle anywhere
  // along the way (the whole swept volume, not sampled check points).
  virtual bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const = 0;

  // Distance from the surface of `body` at `position` to the closest obstacle; <= 0 when in
  // collision. +infinity in an empty world.
  virtual double clearance(const Vec3& position, const RobotBody& body) const = 0;

  // The obstacle point closest to `position`, or nullopt when there are no obstacles.
  virtual std::optional<NearestObstacle> nearestObstacle(const Vec3& position) const = 0;

  // An obstacle point at most `slack_m` farther from `position` than the closest one (nullopt
  // when there are no obstacles), for callers that need a nearby obstacle, not the nearest:
  // backends with a distance field answer in O(1) (the voxel worlds, for slack_m of 2.6 voxels
  // or more). The default is the exact answer, which satisfies any slack.
  virtual std::optional<NearestObstacle> roughNearestObstacle(const Vec3& position,
                                                              double /*slack_m*/) const {
    return nearestObstacle(position);
  }

  // Whether an obstacle lies within `distance_m` of `position` (a ball of that radius there is
  // not free), to within `slack_m`: true whenever one lies within distance_m, false whenever none
  // lies within distance_m + slack_m, either answer between. For callers that need the ball's
  // verdict only roughly (the trajectory-aware sampler's trigger and fail-safe balls): backends
  // with an occupancy grid answer from one bit (the voxel worlds, for slack_m of 1.75 voxels or
  // more), skipping the exact test at obstacle borders. The default is the exact answer.
  virtual bool obstacleNear(const Vec3& position, double distance_m, double /*slack_m*/) const {
    // A ball of no valid radius (NaN, negative, infinite) is never "nothing near".
    if (!(distance_m >= 0.0 && distance_m < std::numeric_limits<double>::infinity())) return true;
    return !isFree(position, RobotBody::sphere(distance_m));
  }
  // One representative point per obstacle element within `radius_m` of `center` (a voxel
  // centre for voxel maps, the closest point of each primitive for primitive worlds).
  virtual std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const = 0;

  // Builds whatever the implementation keeps per robot body (the voxel worlds' dilated grids)
  // now, so the first timed query does not pay for it. Optional: queries build it on demand.
  virtual void prepare(const RobotBody& /*body*/) const {}

  // `body`'s occupancy grid when this backend keeps one covering every obstacle it answers
  // for, else nullopt (the default): then isFree / isSegmentFree are the only way to ask.
  virtual std::optional<BodyOccupancyGrid> occupancyGrid(const RobotBody& /*body*/) const {
    return std::nullopt;
  }

  // The obstacle resolution: voxel size for voxel maps, the configured resolution for
  // primitive worlds. Grid planners use it as their lattice spacing.
  virtual double resolution_m() const = 0;
};

using ObstacleQueryPtr = std::shared_ptr<const ObstacleQuery>;

}  // namespace mavplan
