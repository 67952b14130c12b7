#include <mavplan/sim/ground_truth.hpp>

#include <algorithm>
#include <limits>
#include <string>

namespace mavplan::sim {

CollisionMonitor::CollisionMonitor(const World& world, double body_radius_m)
    : world_(world),
      radius_m_(body_radius_m),
      in_contact_(1 + world.static_obstacles.size() + world.moving_obstacles.size(), 0) {}

namespace {
// Visits the body-surface clearance to each obstacle, in in_contact_ order.
template <class F>
void forEachClearance(const World& w, const Vec3& p, double r, double t_s, bool include_ground, F&& f) {
  std::size_t i = 0;
  if (w.ground && include_ground) f(i, p.z() - r);
  ++i;
  for (const Shape& s : w.static_obstacles) f(i++, signedDistance(s, p) - r);
  for (const MovingObstacle& m : w.moving_obstacles) f(i++, signedDistance(m.at(t_s), p) - r);
}
}  // namespace

std::string CollisionMonitor::obstacleName(std::size_t index) const {
  if (index == 0) return "ground";
  if (index <= world_.static_obstacles.size()) return "static " + std::to_string(index - 1);
  return "moving " + std::to_string(index - 1 - world_.static_obstacles.size());
}

double CollisionMonitor::clearance(const Vec3& position, double t_s, bool include_ground) const {
  double c = std::numeric_limits<double>::infinity();
  forEachClearance(world_, position, radius_m_, t_s, include_ground,
                   [&](std::size_t, double d) { c = std::min(c, d); });
  return c;
}

double CollisionMonitor::update(const Vec3& position, double t_s, bool include_ground) {
  std::vector<char> now(in_contact_.size(), 0);
  double c = std::numeric_limits<double>::infinity();
  forEachClearance(world_, position, radius_m_, t_s, include_ground, [&](std::size_t i, double d) {
    c = std::min(c, d);
    if (d <= 0.0) {
      now[i] = 1;
      if (!in_contact_[i]) {
        ++truth_.collisions;
        if (truth_.contacts.size() < 100) truth_.contacts.push_back({t_s, obstacleName(i), position});
      }
    }
  });
  in_contact_.swap(now);
  truth_.clearance_m = c;
  truth_.min_clearance_m = std::min(truth_.min_clearance_m, c);
  return c;
}

}  // namespace mavplan::sim
