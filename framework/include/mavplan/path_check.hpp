#pragma once
// Whether a planner's path can be flown, whatever planner produced it: every point finite and
// inside the bounds, the ends where they should be, every segment free for the body.
#include <mavplan/geometry.hpp>
#include <mavplan/obstacle_query.hpp>

#include <optional>
#include <string>

namespace mavplan {

struct PathCheck {
  const ObstacleQuery* map = nullptr;  // segments checked against it (none: not checked)
  RobotBody body = RobotBody::sphere(0.3);
  std::optional<Vec3> start, goal;  // the ends must lie within tolerance_m of these
  double tolerance_m = 1e-3;
  std::optional<Aabb> bounds;  // every point inside (none: not checked)
};

// Why `path` fails `check` ("waypoint 3 (1.00 2.00 nan) is not finite", "segment 4-5 (…) is not
// free for a 0.60 m body"), or "" if it passes.
std::string pathDefect(const Path3& path, const PathCheck& check);

}  // namespace mavplan
