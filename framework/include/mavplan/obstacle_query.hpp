#pragma once
// The read side of every obstacle representation: a static world loaded from a file, or a
// snapshot of a map built from clouds. Implementations are immutable after construction, so
// all methods are const and safe to call from several threads at once.
#include <mavplan/geometry.hpp>

#include <memory>
#include <optional>
#include <vector>

namespace mavplan {

struct NearestObstacle {
  Vec3 point;         // the closest obstacle point found
  double distance_m;  // from the query point to `point`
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

  // One representative point per obstacle element within `radius_m` of `center` (a voxel
  // centre for voxel maps, the closest point of each primitive for primitive worlds).
  virtual std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const = 0;

  // Builds whatever the implementation keeps per robot body (the voxel worlds' dilated grids)
  // now, so the first timed query does not pay for it. Optional: queries build it on demand.
  virtual void prepare(const RobotBody& /*body*/) const {}

  // The obstacle resolution: voxel size for voxel maps, the configured resolution for
  // primitive worlds. Grid planners use it as their lattice spacing.
  virtual double resolution_m() const = 0;
};

using ObstacleQueryPtr = std::shared_ptr<const ObstacleQuery>;

}  // namespace mavplan
