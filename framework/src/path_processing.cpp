#include <mavplan/path_processing.hpp>

#include <mavplan/bspline.hpp>
#include <mavplan/ompl_collision.hpp>

#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavplan {

const char* toString(Smoothing smoothing) {
  switch (smoothing) {
    case Smoothing::BSpline:
      return "bspline";
    case Smoothing::Shortcut:
      return "shortcut";
    case Smoothing::None:
      return "none";
  }
  return "?";
}

namespace {

bool polylineFree(const Path3& path, const ObstacleQuery& obstacles, const RobotBody& body) {
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!obstacles.isSegmentFree(path[i - 1], path[i], body)) return false;
  return true;
}

std::optional<Path3> bsplineSmooth(const Path3& raw, const ObstacleQuery& obstacles, const RobotBody& body,
                                   double max_segment_m) {
  // Halving the control spacing pulls the curve towards the raw path, which is free.
  for (int attempt = 0; attempt < 4; ++attempt, max_segment_m *= 0.5) {
    const Path3 control = densify(raw, max_segment_m);
    const BSpline spline(control, 2);
    // About four curve points per control point: smooth to the eye, cheap to check.
    const Path3 curve = spline.sample(std::max<std::size_t>(2, 4 * control.size()));
    if (polylineFree(curve, obstacles, body)) return curve;
  }
  return std::nullopt;
}

std::optional<Path3> shortcutSmooth(const Path3& raw, const ObstacleQuery& obstacles, const RobotBody& body,
                                    const std::shared_ptr<ompl::base::SpaceInformation>& si) {
  if (!si) return std::nullopt;
  ompl::geometric::PathGeometric path(si);
  ompl::base::ScopedState<> state(si->getStateSpace());
  for (const Vec3& p : raw) {
    fromVec3(p, state.get());
    path.append(state.get());
  }
  ompl::geometric::PathSimplifier(si).shortcutPath(path);
  Path3 out;
  for (const ompl::base::State* s : path.getStates()) out.push_back(toVec3(s));
  if (!polylineFree(out, obstacles, body)) return std::nullopt;
  return out;
}

}  // namespace

SmoothingResult smoothPath(const Path3& raw, Smoothing method, const ObstacleQuery& obstacles,
                           const RobotBody& body, const std::shared_ptr<ompl::base::SpaceInformation>& si,
                           double max_segment_m) {
  if (raw.size() >= 3) {
    if (method == Smoothing::BSpline)
      if (auto curve = bsplineSmooth(raw, obstacles, body, max_segment_m)) return {*curve, "bspline"};
    if (method == Smoothing::BSpline || method == Smoothing::Shortcut)
      if (auto shortcut = shortcutSmooth(raw, obstacles, body, si)) return {*shortcut, "shortcut"};
  }
  return {raw, "none"};
}

Path3 resampleByArcLength(const Path3& path, std::size_t count) {
  count = std::max<std::size_t>(count, 2);
  if (path.empty()) return {};
  if (path.size() == 1) return Path3(count, path.front());
  const double total = pathLength(path);
  Path3 out{path.front()};
  std::size_t seg = 1;
  double seg_start = 0.0;  // arc length at path[seg - 1]
  for (std::size_t i = 1; i + 1 < count; ++i) {
    const double s = total * static_cast<double>(i) / (count - 1);
    while (seg + 1 < path.size() && seg_start + (path[seg] - path[seg - 1]).norm() < s) {
      seg_start += (path[seg] - path[seg - 1]).norm();
      ++seg;
    }
    const double len = (path[seg] - path[seg - 1]).norm();
    const double t = len > 0.0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
    out.push_back(path[seg - 1] + t * (path[seg] - path[seg - 1]));
  }
  out.push_back(path.back());
  return out;
}

Vec3 closestPointOnPath(const Path3& path, const Vec3& p) {
  if (path.empty()) return p;
  Vec3 best = path.front();
  double best_d2 = (best - p).squaredNorm();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3 a = path[i - 1], ab = path[i] - path[i - 1];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec3 q = a + t * ab;
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best = q;
  }
  return best;
}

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
