#pragma once
// A static obstacle world for planning queries: boxes, spheres, vertical cylinders, OctoMap
// octrees and voxelised point clouds. Primitives are answered with FCL. Collision checks
// against voxels (octrees, point clouds) go through a voxel grid by default: bitmaps dilated
// once per robot body, a cell walk along segments and exact closed-form tests in the thin band
// next to obstacles, giving FCL's answers at grid speed (docs/collision.md, "Voxel worlds").
// Distances (clearance, nearestObstacle) and obstaclesWithin always use FCL / the octree.
//
// Swept-volume checks (isSegmentFree) are exact for a sphere body: the volume a sphere sweeps
// along a segment is a capsule, which FCL checks directly, so no obstacle however thin is
// missed between check points. For an axis-aligned box body the swept volume (a zonotope) is
// covered conservatively: boxes spaced s apart along the segment, each inflated by s/2 on every
// axis, contain every intermediate pose (each pose lies within s/2 of a checked one), with s
// tied to the world resolution and the body size. See docs/collision.md.
#include <mavplan/obstacle_query.hpp>
#include <mavplan/shapes.hpp>

#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace mavplan {

// How isFree / isSegmentFree check voxels: the grid (default), or FCL's OcTree collision (the
// reference the grid is tested against, and the baseline of docs/bench/voxel).
enum class VoxelCollision { Grid, Fcl };

class FclWorld : public ObstacleQuery {
 public:
  // `resolution_m` is reported by resolution_m() and sets the box-body sweep spacing.
  explicit FclWorld(double resolution_m = 0.1);
  ~FclWorld() override;
  FclWorld(const FclWorld&) = delete;
  FclWorld& operator=(const FclWorld&) = delete;

  // Building. Not thread-safe; share the world as `const` once built.
  void addBox(const Vec3& center, const Vec3& size_m, const std::string& name = "");
  void addSphere(const Vec3& center, double radius_m, const std::string& name = "");
  // A vertical cylinder (axis along world z) centred at `center`.
  void addCylinder(const Vec3& center, double radius_m, double height_m, const std::string& name = "");
  // One primitive of shapes.hpp (box, sphere or vertical cylinder).
  void addShape(const Shape& shape, const std::string& name = "");
  // Occupied leaves of an OctoMap octree (unknown space is free).
  void addOctree(std::shared_ptr<const octomap::OcTree> tree, const std::string& name = "");
  // Each point becomes an occupied voxel of `voxel_size_m` (grid-aligned as in OctoMap).
  // Non-finite points are skipped; returns how many were skipped.
  std::size_t addVoxels(const std::vector<Vec3>& points, double voxel_size_m, const std::string& name = "");

  // Before the first query (later calls rebuild the query structures on the next query).
  void setVoxelCollision(VoxelCollision mode);
  VoxelCollision voxelCollision() const;

  std::size_t obstacleCount() const;
  // Names of the obstacles that `body` at `position` touches (for error messages).
  std::vector<std::string> collidingObstacles(const Vec3& position, const RobotBody& body) const;

  bool isFree(const Vec3& position, const RobotBody& body) const override;
  bool isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const override;
  double clearance(const Vec3& position, const RobotBody& body) const override;
  std::optional<NearestObstacle> nearestObstacle(const Vec3& position) const override;
  // From the grid colliders' feature transform when they answer for every obstacle and
  // slack_m covers their bound; else the exact answer.
  std::optional<NearestObstacle> roughNearestObstacle(const Vec3& position, double slack_m) const override;
  // From one bit of the grid colliders' dilation of the ball when they answer for every
  // obstacle and slack_m covers a cell's diagonal (VoxelCollider::kBandSlack); else exact.
  bool obstacleNear(const Vec3& position, double distance_m, double slack_m) const override;
  std::vector<Vec3> obstaclesWithin(const Vec3& center, double radius_m) const override;
  double resolution_m() const override;
  void prepare(const RobotBody& body) const override;
  // The grid collider's view when the world is one voxel tree answered by the grid (no
  // primitives, no second tree, `voxel_collision: grid`); nullopt otherwise.
  std::optional<BodyOccupancyGrid> occupancyGrid(const RobotBody& body) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavplan
