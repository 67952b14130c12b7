// Seeded encounters (see encounters.hpp).
#include "encounters.hpp"

#include "seeded_random.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/shapes.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace mavplan::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// A [min, max] range (or one number: both ends), drawn uniformly.
struct Range {
  double lo = 0.0, hi = 0.0;
  double draw(std::mt19937_64& rng) const { return lo + (hi - lo) * uniform01(rng); }
};
Range readRange(const ConfigNode& parent, const std::string& key, Range fallback, double min, double max) {
  if (!parent.has(key)) return fallback;
  const ConfigNode n = parent.required(key);
  Range r;
  if (n.isSequence()) {
    const std::vector<double> v = n.asDoubles(2);
    r = {v[0], v[1]};
  } else {
    r.lo = r.hi = n.asDouble();
  }
  if (!(r.lo >= min && r.hi <= max && r.lo <= r.hi))
    n.fail("expected a number or [min, max] with " + std::to_string(min) +
           " <= min <= max <= " + std::to_string(max));
  return r;
}

Vec3 turned(const Vec3& v, double angle_rad) {  // about +z
  return Vec3(std::cos(angle_rad) * v.x() - std::sin(angle_rad) * v.y(),
              std::sin(angle_rad) * v.x() + std::cos(angle_rad) * v.y(), v.z());
}

// Length of the closed loop through `points` up to (not including the closing leg) point k.
double loopLengthTo(const std::vector<Vec3>& points, std::size_t k) {
  double s = 0.0;
  for (std::size_t i = 1; i <= k; ++i) s += (points[i] - points[i - 1]).norm();
  return s;
}

}  // namespace

void expandEncounter(const ConfigNode& node, std::uint64_t seed, World& w) {
  node.allowOnly({"family", "route", "vehicle_speed_mps", "start_delay_s", "at_m", "speed_mps", "angle_deg",
                  "timing_s", "lateral_m", "count", "spacing_m", "radius_m", "span_m", "z_m", "shape"});
  const std::string family = node.required("family").asChoice(
      {"crossing", "head_on", "overtaking", "circling", "zigzag", "occluded"});
  const ConfigNode route = node.required("route");
  route.allowOnly({"from", "to"});
  const Vec3 from = route.required("from").asVec3(), to = route.required("to").asVec3();
  Vec3 along = to - from;
  along.z() = 0.0;
  const double route_m = along.norm();
  if (route_m < 1.0) route.fail("'to' must be at least 1 m from 'from' horizontally");
  along /= route_m;
  const Vec3 left(-along.y(), along.x(), 0.0);

  const double vehicle_speed = node.getDouble("vehicle_speed_mps", 1.5, 0.01, 100.0);
  const double start_delay = node.getDouble("start_delay_s", 4.0, 0.0, 1e4);
  const Range at = readRange(node, "at_m", {0.3 * route_m, 0.7 * route_m}, 0.0, route_m);
  const Range speed = readRange(node, "speed_mps", {0.8, 1.5}, 0.0, 100.0);
  const Range angle = readRange(node, "angle_deg", {90.0, 90.0}, 0.0, 180.0);
  const Range timing = readRange(node, "timing_s", {-1.0, 1.0}, -1e4, 1e4);
  const Range lateral = readRange(node, "lateral_m", {-0.5, 0.5}, -1e3, 1e3);
  const Range count = readRange(node, "count", {1.0, 1.0}, 1.0, 50.0);
  const Range spacing = readRange(node, "spacing_m", {1.5, 2.5}, 0.0, 1e3);
  const Range radius = readRange(node, "radius_m", {1.5, 3.0}, 0.1, 1e3);
  const double span = node.getDouble("span_m", 14.0, 1.0, 1e4);
  const double z = node.getDouble("z_m", from.z(), -1e4, 1e4);
  const Shape shape = node.has("shape") ? readShape(node.required("shape"), false) : [] {
    Shape s;
    s.type = Shape::Type::Sphere;
    s.radius_m = 0.4;
    return s;
  }();

  std::mt19937_64 rng(seed);
  const double meet_m = at.draw(rng);
  const int n = static_cast<int>(std::lround(count.draw(rng)));
  const bool from_left = uniform01(rng) < 0.5;
  double offset_along = 0.0;
  for (int i = 0; i < n; ++i) {
    if (i > 0) offset_along += spacing.draw(rng);
    Vec3 meet = from + along * std::min(route_m, meet_m + offset_along);
    meet.z() = z;
    const double v = std::max(1e-3, speed.draw(rng));
    // The vehicle's nominal arrival at the meeting point, shifted by the drawn timing.
    const double t_meet = start_delay + (meet_m + offset_along) / vehicle_speed + timing.draw(rng);
    MovingObstacle m;
    m.shape = shape;
    m.motion.speed_mps = v;
    if (family == "crossing" || family == "occluded") {
      const double a = angle.draw(rng) * kPi / 180.0;
      const Vec3 dir = turned(along, from_left ? -a : a);  // from the left, moving right, or back
      m.motion.pattern = Motion::Pattern::Line;
      m.motion.points = {meet - dir * (0.5 * span), meet + dir * (0.5 * span)};
      m.motion.time_offset_s = 0.5 * span / v - t_meet;  // at `meet` at t_meet
      if (family == "occluded" && i == 0) {
        // A wide trunk between the mover's start and the route, 2.5 m from the meeting point:
        // the mover is hidden until it steps out from behind it.
        Shape trunk;
        trunk.type = Shape::Type::Cylinder;
        trunk.radius_m = 0.6;
        trunk.height_m = 8.0;
        trunk.center = meet - dir * 2.5;
        trunk.center.z() = 4.0;
        w.static_obstacles.push_back(trunk);
      }
    } else if (family == "head_on" || family == "overtaking") {
      const Vec3 side = left * lateral.draw(rng);
      const Vec3 dir = family == "head_on" ? Vec3(-along) : along;
      m.motion.pattern = Motion::Pattern::Line;
      m.motion.points = {meet + side - dir * (0.5 * span), meet + side + dir * (0.5 * span)};
      m.motion.time_offset_s = 0.5 * span / v - t_meet;
    } else if (family == "circling") {
      m.motion.pattern = Motion::Pattern::Circle;
      m.motion.center = meet + left * lateral.draw(rng);
      m.motion.radius_m = radius.draw(rng);
      m.motion.phase_deg = 360.0 * uniform01(rng);
      m.motion.clockwise = uniform01(rng) < 0.5;
    } else {  // zigzag: across the route and back, four legs towards the vehicle, in a loop
      const double half = radius.draw(rng);  // half the zig-zag's width
      const double leg = spacing.draw(rng);  // along the route per leg
      std::vector<Vec3> points;
      for (int k = -2; k <= 2; ++k)
        points.push_back(meet - along * (k * leg) + left * ((k % 2 == 0 ? 1.0 : -1.0) * half));
      m.motion.pattern = Motion::Pattern::Waypoints;
      m.motion.points = points;
      // Halfway along the middle leg (it crosses the route there) at t_meet.
      const double s_mid = 0.5 * (loopLengthTo(points, 2) + loopLengthTo(points, 3));
      m.motion.time_offset_s = s_mid / v - t_meet;
    }
    w.moving_obstacles.push_back(m);
  }
}

}  // namespace mavplan::sim
