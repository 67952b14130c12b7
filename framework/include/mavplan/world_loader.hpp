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
//   voxel_collision: grid | fcl                  # optional, default grid: how voxels are checked
//                                                # (docs/collision.md, "Voxel worlds")
// Any combination of obstacles, octomap and point_cloud may be given; none is an empty world.
#include <mavplan/config.hpp>
#include <mavplan/planning.hpp>  // LoadedWorld, PlanningProblem
#include <mavplan/world.hpp>

#include <string>

namespace mavplan {

LoadedWorld loadWorld(const ConfigNode& node);
LoadedWorld loadWorldFile(const std::string& path);

// robot: {shape: sphere, radius_m: 0.3} | {shape: box, size_m: [x, y, z]}
RobotBody loadRobotBody(const ConfigNode& node);

// Keys: world, robot, start, goal, planner (optional), target_trajectory (optional).
PlanningProblem loadProblem(const std::string& path);
PlanningProblem loadProblem(const ConfigNode& node);

}  // namespace mavplan
