#include <mavplan/path_check.hpp>

#include <cstdio>

namespace mavplan {

namespace {
std::string at(const Vec3& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.2f %.2f %.2f)", p.x(), p.y(), p.z());
  return b;
}
}  // namespace

std::string pathDefect(const Path3& path, const PathCheck& check) {
  if (path.size() < 2) return "has " + std::to_string(path.size()) + " waypoint(s), needs at least 2";
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (!path[i].allFinite()) return "waypoint " + std::to_string(i) + " " + at(path[i]) + " is not finite";
    if (check.bounds && !check.bounds->contains(path[i]))
      return "waypoint " + std::to_string(i) + " " + at(path[i]) + " is outside the planning bounds " +
             at(check.bounds->min) + "-" + at(check.bounds->max);
  }
  if (check.start && (path.front() - *check.start).norm() > check.tolerance_m)
    return "starts at " + at(path.front()) + ", not at the start " + at(*check.start);
  if (check.goal && (path.back() - *check.goal).norm() > check.tolerance_m)
    return "ends at " + at(path.back()) + ", not at the goal " + at(*check.goal);
  if (check.map)
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      if (!check.map->isSegmentFree(path[i], path[i + 1], check.body)) {
        char b[64];
        std::snprintf(b, sizeof b, "%.2f m", check.body.boundingRadius());
        return "segment " + std::to_string(i) + "-" + std::to_string(i + 1) + " " + at(path[i]) + " -> " +
               at(path[i + 1]) + " is not free for the " + b + " body";
      }
  return "";
}

}  // namespace mavplan
