#pragma once
// Plugin kind "map": an obstacle map fed by point clouds. The cloud thread is the only writer;
// readers (planner, estimator) take an immutable snapshot, so a planner never sees a
// half-updated map and never blocks the writer for longer than a pointer swap.
#include <mavplan/obstacle_query.hpp>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace mavplan {

// A cloud already in the world frame (the perception pipeline transforms and filters it).
struct PointCloud {
  double stamp_s = 0.0;
  std::vector<Eigen::Vector3f> points;
};

class ObstacleMap {
 public:
  virtual ~ObstacleMap() = default;

  // Inserts one processed cloud observed from `sensor_pose`. Called by one thread only.
  virtual void insert(const PointCloud& cloud_world, const Pose& sensor_pose) = 0;

  // The map as of the last completed insert. Cheap; safe from any thread.
  virtual ObstacleQueryPtr snapshot() const = 0;
};

}  // namespace mavplan
