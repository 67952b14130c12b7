#pragma once
// Seeded random planning problems for benchmarks: the same options (seed included) give
// byte-identical YAML on any machine and compiler.
//
// Determinism: random numbers come from std::mt19937_64 (its sequence is fixed by the
// standard) through our own mapping, never std::uniform_*_distribution (whose output the
// standard leaves to the library). Every length is drawn as a whole number of millimetres, by
// unbiased integer rejection, so no floating-point rounding (or FMA contraction) can differ
// between machines, and the YAML holds each value exactly as drawn. Consequently every length
// option must itself be a whole number of millimetres (ConfigError otherwise).
//
// Generators:
//   boxes  - the paper's Table 1 setting: a 10 m cube at 0.1 m, 60 axis-aligned boxes with every
//            side uniform in [0.2, 1.0) m and centres uniform in the bounds, robot sphere 0.3 m,
//            start (0, 0, 0), goal (8.9, 9.9, 9.9).
//   forest - 10 x 10 x 5 m, 30 full-height vertical trunks, radius uniform in [0.1, 0.25] m,
//            centres uniform in x [1.5, 8.5], y [0, 10], at least 0.9 m between trunk surfaces
//            (a violating trunk is redrawn), robot sphere 0.3 m, start (0.5, 5, 2.5),
//            goal (9.5, 5, 2.5).
// A start or goal whose body is not free is moved to the nearest free point (nudgeToFree).
#include <mavplan/geometry.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mavplan {

class FclWorld;

struct BoxesOptions {
  std::uint64_t seed = 0;
  int count = 60;
  double min_size_m = 0.2;  // every side uniform in [min_size_m, max_size_m)
  double max_size_m = 1.0;
  double robot_radius_m = 0.3;
  Aabb bounds{Vec3(0, 0, 0), Vec3(10, 10, 10)};  // box centres uniform in here (closed)
  double resolution_m = 0.1;                     // the world's; also the nudge lattice step
  Vec3 start = Vec3(0, 0, 0);                    // nominal; nudged if not free
  Vec3 goal = Vec3(8.9, 9.9, 9.9);
  double nudge_search_m = 3.0;  // how far nudgeToFree looks before giving up
};

struct ForestOptions {
  std::uint64_t seed = 0;
  int count = 30;
  double min_radius_m = 0.1;  // trunk radius uniform in [min_radius_m, max_radius_m] (closed)
  double max_radius_m = 0.25;
  double min_gap_m = 0.9;      // between trunk surfaces: > 2 * robot radius keeps every gap passable
  double trunk_x_min_m = 1.5;  // trunk centres: x uniform in [trunk_x_min_m, trunk_x_max_m],
  double trunk_x_max_m = 8.5;  // y uniform over the bounds; trunks span the full height
  double robot_radius_m = 0.3;
  Aabb bounds{Vec3(0, 0, 0), Vec3(10, 10, 5)};
  double resolution_m = 0.1;
  Vec3 start = Vec3(0.5, 5, 2.5);
  Vec3 goal = Vec3(9.5, 5, 2.5);
  int max_tries_per_trunk = 10000;  // redraws of one trunk before giving up (ConfigError)
  double nudge_search_m = 3.0;
};

// The default forest stretched along x to `length_m` (>= 4 m): bounds [0, length] × [0, 10] ×
// [0, 5], trunks in x [1.5, length - 1.5], goal (length - 0.5, 5, 2.5). `--length` on the CLI.
ForestOptions forestOfLength(double length_m);

struct GeneratedBox {
  Vec3 center;
  Vec3 size_m;  // full edge lengths
};

struct GeneratedCylinder {  // vertical
  Vec3 center;
  double radius_m = 0.0;
  double height_m = 0.0;
};

// A generated problem: the data, and the same data as problem-file YAML. Every number in the
// structs equals the one the YAML parses to (both are millimetres / 1000.0).
struct GeneratedProblem {
  std::string generator;  // "boxes" | "forest"
  std::uint64_t seed = 0;
  std::string command;  // the `mavplan generate ...` line that regenerates it (empty if none can)
  Aabb bounds;
  double resolution_m = 0.1;
  RobotBody robot;
  std::vector<GeneratedBox> boxes;
  std::vector<GeneratedCylinder> cylinders;
  Vec3 nominal_start = Vec3::Zero(), nominal_goal = Vec3::Zero();  // before nudging
  Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
  std::string yaml;  // a complete problem file (inline world), with a header comment
};

// Throw ConfigError for invalid options, or when no start/goal/trunk placement can be found.
GeneratedProblem generateBoxes(const BoxesOptions& options);
GeneratedProblem generateForest(const ForestOptions& options);

// The obstacles of `problem` as an FclWorld (what loadProblem would build from its YAML).
void addObstacles(FclWorld& world, const GeneratedProblem& problem);

// The nearest point to `nominal` on the lattice nominal + step * (i, j, k) that lies inside
// `bounds` and where `body` is free with at least 1 mm clearance (so no answer hangs on
// rounding at exact contact). Nearest by Euclidean distance, ties broken by (i, j, k)
// lexicographically; `nominal` itself when it qualifies. Searches up to `max_distance_m`;
// ConfigError (naming `what`) if nothing qualifies. `nominal` and `step_m` should be whole
// millimetres (they are rounded to them).
Vec3 nudgeToFree(const FclWorld& world, const Aabb& bounds, const Vec3& nominal, const RobotBody& body,
                 double step_m, double max_distance_m, const std::string& what);

}  // namespace mavplan
