#pragma once
// The metrics reported with every solution: length, clearance, deviation from the target
// trajectory and the paper's path cost.
#include <mavplan/obstacle_query.hpp>
#include <mavplan/smoothing.hpp>

#include <string>

namespace mavplan {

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
