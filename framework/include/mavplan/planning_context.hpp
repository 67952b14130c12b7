#pragma once
// What a planner plugin may know about the query beyond OMPL's SpaceInformation: the obstacles
// (for nearest-obstacle queries) and the target trajectory the path should stay close to.
#include <mavplan/geometry.hpp>
#include <mavplan/obstacle_query.hpp>

namespace mavplan {

struct PlanningContext {
  ObstacleQueryPtr obstacles;  // may be null when a plugin is only being described
  RobotBody robot;
  Vec3 start = Vec3::Zero();  // the query's start and goal (samplers shape their space by them)
  Vec3 goal = Vec3::Zero();
  Path3 target_trajectory;  // the path to stay close to; at least start -> goal
  Aabb bounds;
};

}  // namespace mavplan
