// World YAML parsing, the forest generator, motion patterns and signed distances.
#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/limits.hpp>
#include <mavplan/sim/world.hpp>

#include "encounters.hpp"
#include "seeded_random.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace mavplan::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

// [lo, hi] written as a two-number list.
std::pair<double, double> parseRange(const ConfigNode& node, double min) {
  const std::vector<double> v = node.asDoubles(2);
  if (!(v[0] >= min) || !(v[1] >= v[0]))
    node.fail("expected [min, max] with " + std::to_string(min) + " <= min <= max");
  return {v[0], v[1]};
}

ForestSpec parseForest(const ConfigNode& node) {
  node.allowOnly({"area", "density_per_m2", "trunk_radius_m", "height_m", "min_gap_m", "keep_out"});
  ForestSpec f;
  const ConfigNode area = node.required("area");
  area.allowOnly({"min", "max"});
  const std::vector<double> lo = area.required("min").asDoubles(2), hi = area.required("max").asDoubles(2);
  if (!(hi[0] > lo[0] && hi[1] > lo[1])) area.fail("max must exceed min on both axes");
  for (double v : {lo[0], lo[1], hi[0], hi[1]})
    if (!(std::abs(v) <= kMaxCoordinate_m)) area.fail("must lie within ±100 km (limits.hpp)");
  f.min_x = lo[0];
  f.min_y = lo[1];
  f.max_x = hi[0];
  f.max_y = hi[1];
  f.density_per_m2 = node.required("density_per_m2").asDouble(0.0, 10.0);
  constexpr double kMaxTrees = 1e6;
  if (f.density_per_m2 * (hi[0] - lo[0]) * (hi[1] - lo[1]) > kMaxTrees)
    node.fail("density_per_m2 over this area would place more than 1,000,000 trees");
  if (auto r = node.optional("trunk_radius_m"))
    std::tie(f.min_radius_m, f.max_radius_m) = parseRange(*r, 1e-3);
  if (auto h = node.optional("height_m")) std::tie(f.min_height_m, f.max_height_m) = parseRange(*h, 1e-3);
  f.min_gap_m = node.getDouble("min_gap_m", 0.0, 0.0);
  if (auto keep = node.optional("keep_out")) {
    for (const ConfigNode& k : keep->elements()) {
      k.allowOnly({"center", "radius_m"});
      const std::vector<double> c = k.required("center").asDoubles(2);
      f.keep_out.push_back({c[0], c[1], k.required("radius_m").asDouble(0.0)});
    }
  }
  return f;
}

Motion parseMotion(const ConfigNode& node) {
  Motion m;
  const std::string pattern = node.required("pattern").asChoice({"line", "waypoints", "circle"});
  if (pattern == "line") {
    node.allowOnly({"pattern", "from", "to", "speed_mps", "time_offset_s"});
    m.pattern = Motion::Pattern::Line;
    m.points = {node.required("from").asVec3(), node.required("to").asVec3()};
    if ((m.points[1] - m.points[0]).norm() < 1e-9) node.required("to").fail("must differ from 'from'");
  } else if (pattern == "waypoints") {
    node.allowOnly({"pattern", "points", "speed_mps", "time_offset_s"});
    m.pattern = Motion::Pattern::Waypoints;
    const ConfigNode points = node.required("points");
    m.points = points.asVec3List();
    if (m.points.size() < 2) points.fail("a waypoint loop needs at least 2 points");
    double perimeter = 0.0;
    for (std::size_t i = 0; i < m.points.size(); ++i)
      perimeter += (m.points[(i + 1) % m.points.size()] - m.points[i]).norm();
    if (perimeter < 1e-9) points.fail("the points must not all coincide");
  } else {
    node.allowOnly({"pattern", "center", "radius_m", "phase_deg", "clockwise", "speed_mps", "time_offset_s"});
    m.pattern = Motion::Pattern::Circle;
    m.center = node.required("center").asVec3();
    m.radius_m = node.required("radius_m").asDouble(1e-6);
    m.phase_deg = node.getDouble("phase_deg", 0.0);
    m.clockwise = node.getBool("clockwise", false);
  }
  m.speed_mps = node.required("speed_mps").asDouble(0.0, 1000.0);
  m.time_offset_s = node.getDouble("time_offset_s", 0.0);
  return m;
}

// Position `s` metres along the closed polyline `points` (s >= 0).
Vec3 alongLoop(const std::vector<Vec3>& points, double s) {
  double perimeter = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i)
    perimeter += (points[(i + 1) % points.size()] - points[i]).norm();
  s = std::fmod(s, perimeter);
  if (s < 0) s += perimeter;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& a = points[i];
    const Vec3& b = points[(i + 1) % points.size()];
    const double len = (b - a).norm();
    if (s <= len && len > 0) return a + (b - a) * (s / len);
    s -= len;
  }
  return points.front();
}

}  // namespace

Vec3 motionPosition(const Motion& m, double t_s) {
  const double s = m.speed_mps * (t_s + m.time_offset_s);
  switch (m.pattern) {
    case Motion::Pattern::Line: {
      // Back and forth: a loop over {from, to} is exactly the bounce.
      return alongLoop(m.points, s);
    }
    case Motion::Pattern::Waypoints:
      return alongLoop(m.points, s);
    case Motion::Pattern::Circle: {
      const double angle = m.phase_deg * kPi / 180.0 + (m.clockwise ? -1.0 : 1.0) * s / m.radius_m;
      return m.center + m.radius_m * Vec3(std::cos(angle), std::sin(angle), 0.0);
    }
  }
  return Vec3::Zero();
}

std::vector<Shape> generateForest(const ForestSpec& f, std::uint64_t seed) {
  if (!(f.max_x > f.min_x && f.max_y > f.min_y)) throw ConfigError("forest: empty area");
  if (!(f.min_radius_m > 0 && f.max_radius_m >= f.min_radius_m && f.min_height_m > 0 &&
        f.max_height_m >= f.min_height_m && f.density_per_m2 >= 0 && f.min_gap_m >= 0))
    throw ConfigError("forest: radius and height ranges must be positive [min, max], density and gap >= 0");
  const double area = (f.max_x - f.min_x) * (f.max_y - f.min_y);
  const long count = std::lround(f.density_per_m2 * area);
  std::mt19937_64 rng(seed);
  std::vector<Shape> trees;
  trees.reserve(static_cast<std::size_t>(count));
  for (long i = 0; i < count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < f.max_tries_per_tree && !placed; ++attempt) {
      Shape t;
      t.type = Shape::Type::Cylinder;
      const double x = uniform(rng, f.min_x, f.max_x), y = uniform(rng, f.min_y, f.max_y);
      t.radius_m = uniform(rng, f.min_radius_m, f.max_radius_m);
      t.height_m = uniform(rng, f.min_height_m, f.max_height_m);
      t.center = Vec3(x, y, 0.5 * t.height_m);
      bool ok = true;
      for (const KeepOut& k : f.keep_out)
        if (std::hypot(x - k.x, y - k.y) < k.radius_m + t.radius_m) ok = false;
      if (ok && f.min_gap_m > 0)
        for (const Shape& o : trees)
          if (std::hypot(x - o.center.x(), y - o.center.y()) < t.radius_m + o.radius_m + f.min_gap_m) {
            ok = false;
            break;
          }
      if (ok) {
        trees.push_back(t);
        placed = true;
      }
    }
    if (!placed)
      throw ConfigError("forest: could not place tree " + std::to_string(i + 1) + " of " +
                        std::to_string(count) + " in " + std::to_string(f.max_tries_per_tree) +
                        " tries; lower density_per_m2 or min_gap_m, or shrink keep_out");
  }
  return trees;
}

World parseWorld(const ConfigNode& node, std::uint64_t seed) {
  if (!node.isMap()) node.fail("a world must be a map");
  node.allowOnly({"bounds", "ground", "obstacles", "forests", "moving_obstacles", "encounters"});
  World w;
  const ConfigNode bounds = node.required("bounds");
  bounds.allowOnly({"min", "max"});
  w.bounds.min = bounds.required("min").asVec3();
  w.bounds.max = bounds.required("max").asVec3();
  if (!(w.bounds.max.array() > w.bounds.min.array()).all()) bounds.fail("max must exceed min on every axis");
  if (!(w.bounds.min.cwiseAbs().maxCoeff() <= kMaxCoordinate_m &&
        w.bounds.max.cwiseAbs().maxCoeff() <= kMaxCoordinate_m))
    bounds.fail("must lie within ±100 km on every axis (limits.hpp)");
  w.ground = node.getBool("ground", true);
  if (auto obstacles = node.optional("obstacles"))
    for (const ConfigNode& o : obstacles->elements()) w.static_obstacles.push_back(readShape(o));
  if (auto forests = node.optional("forests")) {
    std::uint64_t index = 0;
    for (const ConfigNode& f : forests->elements()) {
      const ForestSpec spec = parseForest(f);
      try {
        // Each forest its own stream, so adding one does not reshuffle the others.
        for (Shape& t : generateForest(spec, seed * 0x9E3779B97F4A7C15ULL + index++))
          w.static_obstacles.push_back(t);
      } catch (const ConfigError& e) {
        f.fail(e.what());
      }
    }
  }
  if (auto movers = node.optional("moving_obstacles")) {
    for (const ConfigNode& m : movers->elements()) {
      m.allowOnly({"shape", "motion"});
      MovingObstacle mo;
      mo.shape = readShape(m.required("shape"), false);
      mo.motion = parseMotion(m.required("motion"));
      w.moving_obstacles.push_back(mo);
    }
  }
  if (auto encounters = node.optional("encounters")) {
    std::uint64_t index = 0;
    for (const ConfigNode& e : encounters->elements())  // streams apart from the forests'
      expandEncounter(e, (seed ^ 0xE4C0u) * 0xBF58476D1CE4E5B9ULL + index++, w);
  }
  return w;
}

World loadWorldFile(const std::string& path, std::uint64_t seed) {
  return parseWorld(ConfigNode::loadFile(path), seed);
}

}  // namespace mavplan::sim
