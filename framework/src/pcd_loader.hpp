#pragma once
// Private to mavplan_world_io: the only place that sees PCL, so PCL's headers and libraries
// stay out of everything else.
#include <mavplan/geometry.hpp>

#include <string>
#include <vector>

namespace mavplan::detail {

// The x, y, z of every point in a .pcd file (ASCII or binary), NaN points included; the caller
// decides what to do with them. Throws std::runtime_error when the file cannot be read.
std::vector<Vec3> loadPcdPoints(const std::string& path);

}  // namespace mavplan::detail
