#pragma once
// A generated problem as a voxel world: `mavplan generate ... --format bt` (docs/bench/voxel).
#include <mavplan/world_generator.hpp>

#include <cstddef>
#include <optional>
#include <string>

namespace mavplan {

struct VoxelProblem {
  std::size_t occupied_voxels = 0;
  std::string yaml;  // the problem file that loads the .bt (inline world, octomap: <bt_name>)
};

// Rasterises `problem`'s primitives into an OctoMap at the problem's resolution (a voxel is
// occupied when its box meets a primitive, so the voxel world contains the primitive one) and
// writes it to `bt_path`. With `robot_box_m` the robot becomes that axis-aligned box and the
// start and goal are nudged to the nearest points where it is free in the voxel world.
// `command` is the line that regenerates both files (written into the YAML's header).
// ConfigError when the file cannot be written or no free start/goal is found.
VoxelProblem exportVoxelProblem(const GeneratedProblem& problem, const std::optional<Vec3>& robot_box_m,
                                const std::string& bt_path, const std::string& bt_name,
                                const std::string& command);

}  // namespace mavplan
