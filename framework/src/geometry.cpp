#include <mavplan/geometry.hpp>

#include <algorithm>

namespace mavplan {

double pathLength(const Path3& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

RobotBody inflated(const RobotBody& body, double margin_m) {
  RobotBody b = body;
  b.radius_m += margin_m;
  b.size_m += Vec3::Constant(2.0 * margin_m);
  return b;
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

}  // namespace mavplan
