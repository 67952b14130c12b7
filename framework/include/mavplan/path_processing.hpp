#pragma once
// What happens to a planner's raw path: smoothing (never returning a colliding path) and the
// metrics reported with every solution.
#include <mavplan/obstacle_query.hpp>

#include <memory>
#include <string>

namespace ompl::base {
class SpaceInformation;
}

namespace mavplan {

enum class Smoothing { BSpline, Shortcut, None };
const char* toString(Smoothing smoothing);

struct SmoothingResult {
  Path3 path;
  // What was actually returned: "bspline", "shortcut" or "none" (the raw path) — a B-spline
  // that collides falls back to shortcutting, and that to the raw path.
  std::string used;
};

// Smooths `raw` and re-checks the result against `obstacles` segment by segment (the returned
// polyline is exactly what is checked). The B-spline is fitted to the raw path densified to
// `max_segment_m` so it cannot cut corners by more than a fraction of that; on collision the
// spacing is halved a few times before falling back. Shortcutting uses OMPL's PathSimplifier on
// `si` (its motion validator checks the swept volume).
SmoothingResult smoothPath(const Path3& raw, Smoothing method, const ObstacleQuery& obstacles,
                           const RobotBody& body, const std::shared_ptr<ompl::base::SpaceInformation>& si,
                           double max_segment_m = 0.5);

// Resamples a polyline at `count` points equally spaced in arc length (ends kept).
Path3 resampleByArcLength(const Path3& path, std::size_t count);

// Closest point to `p` on the polyline `path`.
Vec3 closestPointOnPath(const Path3& path, const Vec3& p);

// The paper's path cost (its "3D Planner Performance" section): q^T A q / T^T A T, with A the
// tridiagonal (2, -1) matrix. The paper leaves the sampling open; here both paths are
// resampled at equal arc length to `points` points and taken relative to their first point.
// Then q^T A q = |q_n - q_1|^2 + sum |q_{i+1} - q_i|^2 (per axis), so the cost grows with the
// path's length and with where it ends; 1 means "like the target". The default of 10 points
// keeps the length term visible (with many points the end-point term dominates and every cost
// tends to 1). Returns NaN when the target has zero energy (a single point).
double pathCost(const Path3& path, const Path3& target, std::size_t points = 10);

struct PathMetrics {
  double length_m = 0.0;           // raw
  double smoothed_length_m = 0.0;  // after smoothing (= raw when not smoothed)
  double min_clearance_m = 0.0;    // of the smoothed path: body surface to nearest obstacle
  double mean_deviation_m = 0.0;   // smoothed path to the target trajectory, sampled
  double max_deviation_m = 0.0;
  double path_cost = 0.0;  // pathCost(smoothed, target)
  std::string smoothing;   // what smoothPath actually used
};

// Clearance and deviation are sampled along the path every `step_m`.
PathMetrics computeMetrics(const Path3& raw, const SmoothingResult& smoothed, const Path3& target,
                           const ObstacleQuery& obstacles, const RobotBody& body, double step_m);

}  // namespace mavplan
