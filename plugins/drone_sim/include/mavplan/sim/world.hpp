#pragma once
// The simulator's true world: a ground plane, static primitives, a seeded random forest and
// moving obstacles with motion patterns. Loaded from a world YAML (see plugins/drone_sim/README.md);
// the same file and seed always give the same world.
#include <mavplan/geometry.hpp>
#include <mavplan/shapes.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mavplan {
class ConfigNode;
}

namespace mavplan::sim {

// The shared primitives (mavplan/shapes.hpp): Shape, signedDistance.
using mavplan::Shape;
using mavplan::signedDistance;

// How a moving obstacle's centre moves; positions are a pure function of time, so any thread
// can evaluate them without shared state.
struct Motion {
  enum class Pattern { Line, Waypoints, Circle };
  Pattern pattern = Pattern::Line;
  std::vector<Vec3> points;    // Line: {from, to} (back and forth); Waypoints: a closed loop
  Vec3 center = Vec3::Zero();  // Circle: in the horizontal plane at center.z
  double radius_m = 0.0;       // Circle
  double phase_deg = 0.0;      // Circle: angle at t = 0, from +x
  bool clockwise = false;      // Circle
  double speed_mps = 0.0;      // along the path
  double time_offset_s = 0.0;  // the pattern is evaluated at t + time_offset_s
};

// Centre of a moving obstacle at simulated time `t_s`.
Vec3 motionPosition(const Motion& motion, double t_s);

struct MovingObstacle {
  Shape shape;  // its centre is replaced by the motion's position
  Motion motion;
  Shape at(double t_s) const { return shape.movedTo(motionPosition(motion, t_s)); }
};

struct World {
  Aabb bounds{Vec3(-50, -50, 0), Vec3(50, 50, 20)};
  bool ground = true;  // the plane z = 0: seen by the lidar and an obstacle for the body
  std::vector<Shape> static_obstacles;
  std::vector<MovingObstacle> moving_obstacles;
};

// Parses a world. `seed` drives the forest generator. ConfigError with file:line:col on any
// unknown key, missing value, wrong type or out-of-range number.
World parseWorld(const ConfigNode& node, std::uint64_t seed);
World loadWorldFile(const std::string& path, std::uint64_t seed);

// Random-forest generator (also used by parseWorld for `forests:` entries).
struct KeepOut {
  double x = 0.0, y = 0.0, radius_m = 0.0;  // no trunk surface inside this circle
};
struct ForestSpec {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;  // area of trunk centres
  double density_per_m2 = 0.0;                        // trees = round(density * area)
  double min_radius_m = 0.1, max_radius_m = 0.25;     // trunk radius uniform in [min, max]
  double min_height_m = 4.0, max_height_m = 8.0;      // trunk height uniform in [min, max]
  double min_gap_m = 0.0;                             // between trunk surfaces (0: may touch)
  std::vector<KeepOut> keep_out;
  int max_tries_per_tree = 1000;  // rejections of one tree before giving up
};
// Trunks standing on z = 0. Deterministic for a seed: mt19937_64 with our own mapping to
// doubles (the standard fixes the engine, not the distributions). Throws ConfigError when a
// tree cannot be placed (area too crowded for density and gap).
std::vector<Shape> generateForest(const ForestSpec& spec, std::uint64_t seed);

}  // namespace mavplan::sim
