#pragma once
// What happens to a planner's raw path before it is flown or reported: smoothing that never
// returns a colliding path.
#include <mavplan/obstacle_query.hpp>
#include <mavplan/planner_options.hpp>  // Smoothing

#include <memory>
#include <string>

namespace ompl::base {
class SpaceInformation;
}

namespace mavplan {

struct SmoothingResult {
  Path3 path;
  // What was actually returned: "bspline", "shortcut", "shortcut_bspline" or "none" (the raw
  // path) — a B-spline that collides falls back to shortcutting, and that to the raw path;
  // shortcut_bspline falls back to the shortcut path, then to the B-spline of the raw path.
  std::string used;
};

// Smooths `raw` and re-checks the result against `obstacles` segment by segment (the returned
// polyline is exactly what is checked). The B-spline is fitted to the raw path densified to
// `max_segment_m` so it cannot cut corners by more than a fraction of that; on collision the
// spacing is halved a few times before falling back. Shortcutting uses OMPL's PathSimplifier on
// `si` (its motion validator checks the swept volume). shortcut_bspline pulls the string
// instead: from each kept point the farthest point of the densified path a free segment
// reaches, then the same along the pulled path's own segments (up to four passes, while it gets
// shorter), which cuts the corners the raw path's points left (forests: 1.17 -> 1.14 x A*'s
// length, docs/bench/voxel/sphere/README.md).
SmoothingResult smoothPath(const Path3& raw, Smoothing method, const ObstacleQuery& obstacles,
                           const RobotBody& body, const std::shared_ptr<ompl::base::SpaceInformation>& si,
                           double max_segment_m = 0.5);

}  // namespace mavplan
