#include <mavplan/path_metrics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavplan {

namespace {

// q^T A q for A = tridiag(-1, 2, -1), summed over the three axes, positions relative to q_1.
double laplacianEnergy(const Path3& q) {
  const Vec3 origin = q.front();
  double e = (q.back() - origin).squaredNorm();  // q_1 - origin = 0 contributes nothing
  for (std::size_t i = 1; i < q.size(); ++i) e += (q[i] - q[i - 1]).squaredNorm();
  return e;
}

}  // namespace

double pathCost(const Path3& path, const Path3& target, std::size_t points) {
  if (path.empty() || target.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double denom = laplacianEnergy(resampleByArcLength(target, points));
  if (!(denom > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return laplacianEnergy(resampleByArcLength(path, points)) / denom;
}

PathMetrics computeMetrics(const Path3& raw, const SmoothingResult& smoothed, const Path3& target,
                           const ObstacleQuery& obstacles, const RobotBody& body, double step_m) {
  PathMetrics m;
  m.length_m = pathLength(raw);
  m.smoothed_length_m = pathLength(smoothed.path);
  m.smoothing = smoothed.used;
  m.path_cost = pathCost(smoothed.path, target);
  const auto samples =
      std::max<std::size_t>(2, static_cast<std::size_t>(std::ceil(m.smoothed_length_m / step_m)) + 1);
  const Path3 dense = resampleByArcLength(smoothed.path, samples);
  m.min_clearance_m = std::numeric_limits<double>::infinity();
  double deviation_sum = 0.0;
  for (const Vec3& p : dense) {
    m.min_clearance_m = std::min(m.min_clearance_m, obstacles.clearance(p, body));
    const double dev = (closestPointOnPath(target, p) - p).norm();
    deviation_sum += dev;
    m.max_deviation_m = std::max(m.max_deviation_m, dev);
  }
  m.mean_deviation_m = dense.empty() ? 0.0 : deviation_sum / dense.size();
  return m;
}

}  // namespace mavplan
