#pragma once
// Loading worlds and planning problems from YAML (library mavplan_world_io, which links PCL
// for .pcd files; the framework core stays free of PCL).
//
// A world node is either a path to a world file or a map:
//   bounds: {min: [x, y, z], max: [x, y, z]}     # required: the planning volume
//   resolution_m: 0.1                            # optional, default 0.1
//   obstacles:                                   # optional primitives
//     - {type: box, center: [x, y, z], size: [sx, sy, sz]}
//     - {type: sphere, center: [x, y, z], radius: r}
//     - {type: cylinder, center: [x, y, z], radius: r, height: h}   # vertical
//   octomap: file.bt | file.ot                   # optional, relative to the YAML file
//   point_cloud: {file: cloud.pcd, resolution_m: 0.1}   # optional; each point a voxel
// Any combination of obstacles, octomap and point_cloud may be given; none is an empty world.
#include <mavplan/config.hpp>
#include <mavplan/world.hpp>

#include <memory>
#include <optional>
#include <string>

namespace mavplan {

struct LoadedWorld {
  Aabb bounds;
  std::shared_ptr<FclWorld> obstacles;
  std::string source;  // file it came from, or the problem file for inline worlds
};

LoadedWorld loadWorld(const ConfigNode& node);
LoadedWorld loadWorldFile(const std::string& path);

// robot: {shape: sphere, radius_m: 0.3} | {shape: box, size_m: [x, y, z]}
RobotBody loadRobotBody(const ConfigNode& node);

struct PlanningProblem {
  std::string name;    // file stem
  std::string source;  // the problem file
  LoadedWorld world;
  RobotBody robot;
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  std::optional<std::string> planner;  // registry id
  Path3 target_trajectory;             // empty = straight line start -> goal
};

// Keys: world, robot, start, goal, planner (optional), target_trajectory (optional).
PlanningProblem loadProblem(const std::string& path);
PlanningProblem loadProblem(const ConfigNode& node);

}  // namespace mavplan
