#include <mavplan/smoothing.hpp>

#include <mavplan/bspline.hpp>
#include <mavplan/geometry.hpp>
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
    case Smoothing::ShortcutBSpline:
      return "shortcut_bspline";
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

// Greedy string pulling: from each kept point, the farthest point of the (densified) path that a
// free straight segment reaches. Deterministic; every kept segment has passed isSegmentFree.
// O(n²) segment checks in the worst case, n = the densified path's points.
Path3 pullString(const Path3& raw, const ObstacleQuery& obstacles, const RobotBody& body,
                 double max_segment_m) {
  const Path3 dense = densify(raw, max_segment_m);
  Path3 out{dense.front()};
  std::size_t from = 0;
  while (from + 1 < dense.size()) {
    std::size_t to = dense.size() - 1;
    while (to > from + 1 && !obstacles.isSegmentFree(dense[from], dense[to], body)) --to;
    out.push_back(dense[to]);
    from = to;
  }
  return out;
}

}  // namespace

SmoothingResult smoothPath(const Path3& raw, Smoothing method, const ObstacleQuery& obstacles,
                           const RobotBody& body, const std::shared_ptr<ompl::base::SpaceInformation>& si,
                           double max_segment_m) {
  if (raw.size() >= 3) {
    if (method == Smoothing::ShortcutBSpline) {
      // The pulled string is free by construction (each segment checked; the densified raw
      // path's own steps are free, so the pull always advances); its spline is re-checked.
      Path3 pulled = pullString(raw, obstacles, body, max_segment_m);
      // Pulled again through points along its own segments, the string cuts the corners the raw
      // path's points left (each pass from points of the last: never longer); a few passes.
      for (int pass = 0; pass < 4 && pulled.size() >= 3; ++pass) {
        Path3 again = pullString(pulled, obstacles, body, 0.5 * max_segment_m);
        if (pathLength(again) > pathLength(pulled) * (1.0 - 1e-3)) break;
        pulled = std::move(again);
      }
      if (polylineFree(pulled, obstacles, body)) {
        if (pulled.size() >= 3)
          if (auto curve = bsplineSmooth(pulled, obstacles, body, max_segment_m))
            return {*curve, "shortcut_bspline"};
        return {pulled, "shortcut"};
      }
      if (auto curve = bsplineSmooth(raw, obstacles, body, max_segment_m)) return {*curve, "bspline"};
    }
    if (method == Smoothing::BSpline)
      if (auto curve = bsplineSmooth(raw, obstacles, body, max_segment_m)) return {*curve, "bspline"};
    if (method == Smoothing::BSpline || method == Smoothing::Shortcut)
      if (auto shortcut = shortcutSmooth(raw, obstacles, body, si)) return {*shortcut, "shortcut"};
  }
  return {raw, "none"};
}

}  // namespace mavplan
