#include <mavplan/world_generator.hpp>

#include <mavplan/errors.hpp>
#include <mavplan/world.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

namespace mavplan {

namespace {

// Lengths are whole micrometres internally (drawn values are whole millimetres; a trunk's
// centre height can be half a millimetre), so all arithmetic that shapes the output is exact.
using Um = long long;
constexpr Um kUmPerMm = 1000;
constexpr double kMaxLengthM = 1e5;  // keeps squared distances in micrometres well inside int64

double metres(Um um) { return static_cast<double>(um) / 1e6; }

// "1.25", "-0.003", "10": the shortest exact decimal for a whole number of micrometres.
std::string text(Um um) {
  const unsigned long long a = um < 0 ? 0ULL - static_cast<unsigned long long>(um) : um;
  std::string s = (um < 0 ? "-" : "") + std::to_string(a / 1000000);
  if (const unsigned long long frac = a % 1000000) {
    char buf[8];
    std::snprintf(buf, sizeof buf, ".%06llu", frac);
    std::string f = buf;
    while (f.back() == '0') f.pop_back();
    s += f;
  }
  return s;
}

// Values that came from micrometres (every generated value does) print exactly.
std::string text(double metres_value) { return text(static_cast<Um>(std::llround(metres_value * 1e6))); }
std::string text(const Vec3& v) { return text(v.x()) + ", " + text(v.y()) + ", " + text(v.z()); }

struct Um3 {
  std::array<Um, 3> v{};
  Um operator[](int i) const { return v[i]; }
  Vec3 vec() const { return Vec3(metres(v[0]), metres(v[1]), metres(v[2])); }
  std::string str(const char* sep = ", ") const { return text(v[0]) + sep + text(v[1]) + sep + text(v[2]); }
};

// `name` is "struct_field (--cli-flag)" or just the field, for messages.
Um toUm(double metres_value, const std::string& generator, const std::string& name) {
  const double mm = metres_value * 1000.0;
  const double rounded = std::round(mm);
  if (!std::isfinite(metres_value) || std::abs(metres_value) > kMaxLengthM || std::abs(mm - rounded) > 1e-6) {
    std::ostringstream out;
    out << generator << ": " << name << " must be a whole number of millimetres within +-" << kMaxLengthM
        << " m (generated worlds are exact on a 1 mm lattice), got " << metres_value;
    throw ConfigError(out.str());
  }
  return static_cast<Um>(rounded) * kUmPerMm;
}

Um3 toUm3(const Vec3& v, const std::string& generator, const std::string& name) {
  return {{toUm(v.x(), generator, name), toUm(v.y(), generator, name), toUm(v.z(), generator, name)}};
}

[[noreturn]] void fail(const std::string& generator, const std::string& message) {
  throw ConfigError(generator + ": " + message);
}

struct UmBox {
  Um3 min, max;
  bool contains(const Um3& p) const {
    for (int i = 0; i < 3; ++i)
      if (p[i] < min[i] || p[i] > max[i]) return false;
    return true;
  }
  Aabb aabb() const { return {min.vec(), max.vec()}; }
};

UmBox toBounds(const Aabb& b, const std::string& generator) {
  UmBox out{toUm3(b.min, generator, "bounds.min"), toUm3(b.max, generator, "bounds.max")};
  for (int i = 0; i < 3; ++i)
    if (!(out.min[i] < out.max[i])) fail(generator, "bounds.min must be < bounds.max on every axis");
  return out;
}

// std::mt19937_64's sequence is fixed by the standard; the mapping to a range is ours, since
// std::uniform_int_distribution's is left to the library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [lo, hi] (lo <= hi). Rejecting the lowest 2^64 mod n outputs leaves a multiple
  // of n values, so `x % n` is exactly uniform.
  Um between(Um lo, Um hi) {
    const std::uint64_t n = static_cast<std::uint64_t>(hi - lo) + 1;
    const std::uint64_t reject_below = (0 - n) % n;
    for (;;) {
      const std::uint64_t x = engine_();
      if (x >= reject_below) return lo + static_cast<Um>(x % n);
    }
  }
  // Uniform over whole millimetres in [lo, hi] (both whole millimetres).
  Um mm(Um lo, Um hi) { return between(lo / kUmPerMm, hi / kUmPerMm) * kUmPerMm; }

 private:
  std::mt19937_64 engine_;
};

void checkCount(int count, const std::string& generator) {
  if (count < 0 || count > 100000)
    fail(generator, "count (--count) must be in [0, 100000], got " + std::to_string(count));
}

Um positiveUm(double v, const std::string& generator, const std::string& name) {
  const Um um = toUm(v, generator, name);
  if (um <= 0) fail(generator, name + " must be > 0, got " + text(um));
  return um;
}

Um3 insideBounds(const Vec3& p, const UmBox& bounds, const std::string& generator, const std::string& name) {
  const Um3 um = toUm3(p, generator, name);
  if (!bounds.contains(um))
    fail(generator, name + " (" + um.str() + ") is outside the bounds [" + bounds.min.str() + "] .. [" +
                        bounds.max.str() + "]");
  return um;
}

// The options both generators share, validated and in micrometres.
struct Common {
  UmBox bounds;
  Um resolution = 0;
  Um robot_radius = 0;
  Um3 start, goal;
  Um nudge_search = 0;
};

Common commonOptions(const std::string& generator, const Aabb& bounds, double resolution_m,
                     double robot_radius_m, const Vec3& start, const Vec3& goal, double nudge_search_m) {
  Common c;
  c.bounds = toBounds(bounds, generator);
  c.resolution = positiveUm(resolution_m, generator, "resolution_m");
  c.robot_radius = positiveUm(robot_radius_m, generator, "robot_radius_m (--robot-radius)");
  c.start = insideBounds(start, c.bounds, generator, "start");
  c.goal = insideBounds(goal, c.bounds, generator, "goal");
  c.nudge_search = toUm(nudge_search_m, generator, "nudge_search_m");
  if (c.nudge_search < 0) fail(generator, "nudge_search_m must be >= 0");
  return c;
}

// Shared tail of both generators: build the world, nudge start and goal, write the YAML.
void finish(GeneratedProblem& p, const Common& c, const std::string& description) {
  p.bounds = c.bounds.aabb();
  p.resolution_m = metres(c.resolution);
  p.robot = RobotBody::sphere(metres(c.robot_radius));
  p.nominal_start = c.start.vec();
  p.nominal_goal = c.goal.vec();
  FclWorld world(p.resolution_m);
  addObstacles(world, p);
  const double step = p.resolution_m, reach = metres(c.nudge_search);
  p.start = nudgeToFree(world, p.bounds, p.nominal_start, p.robot, step, reach,
                        p.generator + " seed " + std::to_string(p.seed) + ": start");
  p.goal = nudgeToFree(world, p.bounds, p.nominal_goal, p.robot, step, reach,
                       p.generator + " seed " + std::to_string(p.seed) + ": goal");
  // Positions come back as lattice points of whole millimetres: print them from millimetres.
  const Um3 start = toUm3(p.start, p.generator, "start"), goal = toUm3(p.goal, p.generator, "goal");

  std::ostringstream y;
  y << "# Generated by mavplan's `" << p.generator << "` world generator, seed " << p.seed
    << ". Do not edit by hand.\n";
  if (!p.command.empty())
    y << "# Regenerate with: " << p.command << "\n";
  else
    y << "# Made through the C++ API with options the CLI lacks; no command regenerates it.\n";
  y << description;
  auto nudged = [&](const char* what, const Um3& from, const Um3& to) {
    if (from.v != to.v)
      y << "# The " << what << " was moved from (" << from.str() << ") to the nearest free point.\n";
  };
  nudged("start", c.start, start);
  nudged("goal", c.goal, goal);
  y << "world:\n";
  y << "  bounds: {min: [" << c.bounds.min.str() << "], max: [" << c.bounds.max.str() << "]}\n";
  y << "  resolution_m: " << text(c.resolution) << "\n";
  if (p.boxes.empty() && p.cylinders.empty())
    y << "  obstacles: []\n";
  else
    y << "  obstacles:\n";
  for (const GeneratedBox& b : p.boxes)
    y << "    - {type: box, center: [" << text(b.center) << "], size: [" << text(b.size_m) << "]}\n";
  for (const GeneratedCylinder& t : p.cylinders)
    y << "    - {type: cylinder, center: [" << text(t.center) << "], radius: " << text(t.radius_m)
      << ", height: " << text(t.height_m) << "}\n";
  y << "robot: {shape: sphere, radius_m: " << text(c.robot_radius) << "}\n";
  y << "start: [" << start.str() << "]\n";
  y << "goal: [" << goal.str() << "]\n";
  p.yaml = y.str();
}

std::string range(Um lo, Um hi, bool closed) {
  return "[" + text(lo) + ", " + text(hi) + (closed ? "]" : ")");
}

}  // namespace

void addObstacles(FclWorld& world, const GeneratedProblem& problem) {
  for (std::size_t i = 0; i < problem.boxes.size(); ++i)
    world.addBox(problem.boxes[i].center, problem.boxes[i].size_m, "box " + std::to_string(i));
  for (std::size_t i = 0; i < problem.cylinders.size(); ++i) {
    const GeneratedCylinder& t = problem.cylinders[i];
    world.addCylinder(t.center, t.radius_m, t.height_m, "trunk " + std::to_string(i));
  }
}

Vec3 nudgeToFree(const FclWorld& world, const Aabb& bounds, const Vec3& nominal, const RobotBody& body,
                 double step_m, double max_distance_m, const std::string& what) {
  constexpr double kMinClearance = 1e-3;
  const std::array<long long, 3> origin{std::llround(nominal.x() * 1000), std::llround(nominal.y() * 1000),
                                        std::llround(nominal.z() * 1000)};
  const long long step = std::llround(step_m * 1000);
  if (step <= 0) throw ConfigError(what + ": the lattice step must be at least 1 mm");
  auto at = [&](long long i, long long j, long long k) {
    return Vec3((origin[0] + step * i) / 1000.0, (origin[1] + step * j) / 1000.0,
                (origin[2] + step * k) / 1000.0);
  };
  auto qualifies = [&](const Vec3& p) {
    return bounds.contains(p) && world.isFree(p, body) && world.clearance(p, body) >= kMinClearance;
  };
  if (qualifies(at(0, 0, 0))) return at(0, 0, 0);

  // Every lattice offset within reach, nearest first; integer squared lengths sort exactly.
  const long long reach = std::llround(max_distance_m * 1000) / step;
  std::vector<std::array<long long, 4>> offsets;  // {i^2 + j^2 + k^2, i, j, k}
  for (long long i = -reach; i <= reach; ++i)
    for (long long j = -reach; j <= reach; ++j)
      for (long long k = -reach; k <= reach; ++k) {
        const long long d2 = i * i + j * j + k * k;
        if (d2 > 0 && d2 <= reach * reach) offsets.push_back({d2, i, j, k});
      }
  std::sort(offsets.begin(), offsets.end());
  for (const auto& o : offsets) {
    const Vec3 p = at(o[1], o[2], o[3]);
    if (qualifies(p)) return p;
  }
  std::ostringstream out;
  out << what << " (" << nominal.x() << ", " << nominal.y() << ", " << nominal.z()
      << "): the robot body is not free there, nor at any " << step_m << " m lattice point within "
      << max_distance_m << " m of it inside the bounds";
  throw ConfigError(out.str());
}

GeneratedProblem generateBoxes(const BoxesOptions& o) {
  const std::string g = "boxes";
  checkCount(o.count, g);
  const Common c =
      commonOptions(g, o.bounds, o.resolution_m, o.robot_radius_m, o.start, o.goal, o.nudge_search_m);
  const Um min_size = positiveUm(o.min_size_m, g, "min_size_m (--min-size)");
  const Um max_size = toUm(o.max_size_m, g, "max_size_m (--max-size)");
  // Half-open [min, max) on the millimetre lattice: whole millimetres min .. max - 1 mm.
  if (!(max_size - kUmPerMm >= min_size))
    fail(g, "max_size_m (--max-size) must be at least 1 mm more than min_size_m (--min-size), got " +
                text(min_size) + " and " + text(max_size));

  GeneratedProblem p;
  p.generator = g;
  p.seed = o.seed;
  // The command only when every option that differs from its default is a CLI flag.
  const BoxesOptions d;
  const bool expressible = o.bounds.min == d.bounds.min && o.bounds.max == d.bounds.max &&
                           o.resolution_m == d.resolution_m && o.start == d.start && o.goal == d.goal &&
                           o.nudge_search_m == d.nudge_search_m;
  if (expressible) {
    p.command = "mavplan generate boxes --seed " + std::to_string(o.seed);
    if (o.count != d.count) p.command += " --count " + std::to_string(o.count);
    if (min_size != toUm(d.min_size_m, g, "")) p.command += " --min-size " + text(min_size);
    if (max_size != toUm(d.max_size_m, g, "")) p.command += " --max-size " + text(max_size);
    if (c.robot_radius != toUm(d.robot_radius_m, g, ""))
      p.command += " --robot-radius " + text(c.robot_radius);
  }

  Rng rng(o.seed);
  for (int n = 0; n < o.count; ++n) {
    // One draw per statement: argument evaluation order is unspecified, draw order must not be.
    Um3 center, size;
    for (int i = 0; i < 3; ++i) center.v[i] = rng.mm(c.bounds.min[i], c.bounds.max[i]);
    for (int i = 0; i < 3; ++i) size.v[i] = rng.mm(min_size, max_size - kUmPerMm);
    p.boxes.push_back({center.vec(), size.vec()});
  }

  std::ostringstream desc;
  desc << "# " << o.count << " axis-aligned boxes, every side uniform in " << range(min_size, max_size, false)
       << " m (whole mm), centres uniform in the bounds";
  if (o.count == d.count && min_size == toUm(d.min_size_m, g, "") && max_size == toUm(d.max_size_m, g, ""))
    desc << "\n# (the paper's Table 1 setting); ";
  else
    desc << ";\n# ";
  desc << "robot sphere " << text(c.robot_radius) << " m; start near (" << c.start.str() << "), goal near ("
       << c.goal.str() << ").\n";
  finish(p, c, desc.str());
  return p;
}

ForestOptions forestOfLength(double length_m) {
  ForestOptions o;
  if (!(length_m >= 4.0) || !std::isfinite(length_m))
    throw ConfigError("forest: length (--length) must be a finite number >= 4 m, got " +
                      std::to_string(length_m));
  o.bounds.max.x() = length_m;
  o.trunk_x_max_m = length_m - 1.5;
  o.goal.x() = length_m - 0.5;
  return o;
}

GeneratedProblem generateForest(const ForestOptions& o) {
  const std::string g = "forest";
  checkCount(o.count, g);
  const Common c =
      commonOptions(g, o.bounds, o.resolution_m, o.robot_radius_m, o.start, o.goal, o.nudge_search_m);
  const Um min_r = positiveUm(o.min_radius_m, g, "min_radius_m (--min-radius)");
  const Um max_r = toUm(o.max_radius_m, g, "max_radius_m (--max-radius)");
  if (max_r < min_r)
    fail(g, "max_radius_m (--max-radius) must be >= min_radius_m (--min-radius), got " + text(min_r) +
                " and " + text(max_r));
  const Um gap = toUm(o.min_gap_m, g, "min_gap_m (--min-gap)");
  if (gap < 0) fail(g, "min_gap_m (--min-gap) must be >= 0, got " + text(gap));
  const Um x_lo = toUm(o.trunk_x_min_m, g, "trunk_x_min_m"), x_hi = toUm(o.trunk_x_max_m, g, "trunk_x_max_m");
  if (x_hi < x_lo) fail(g, "trunk_x_max_m must be >= trunk_x_min_m");
  if (o.max_tries_per_trunk < 1) fail(g, "max_tries_per_trunk must be >= 1");

  GeneratedProblem p;
  p.generator = g;
  p.seed = o.seed;
  // Defaults of the same length: a stretched forest is still one CLI command (--length).
  const double length = o.bounds.max.x();
  const ForestOptions d = length >= 4.0 && std::isfinite(length) ? forestOfLength(length) : ForestOptions{};
  const bool expressible = o.bounds.min == d.bounds.min && o.bounds.max == d.bounds.max &&
                           o.resolution_m == d.resolution_m && o.start == d.start && o.goal == d.goal &&
                           o.nudge_search_m == d.nudge_search_m && o.trunk_x_min_m == d.trunk_x_min_m &&
                           o.trunk_x_max_m == d.trunk_x_max_m &&
                           o.max_tries_per_trunk == d.max_tries_per_trunk;
  if (expressible) {
    p.command = "mavplan generate forest --seed " + std::to_string(o.seed);
    if (length != ForestOptions{}.bounds.max.x()) p.command += " --length " + text(length);
    if (o.count != d.count) p.command += " --count " + std::to_string(o.count);
    if (min_r != toUm(d.min_radius_m, g, "")) p.command += " --min-radius " + text(min_r);
    if (max_r != toUm(d.max_radius_m, g, "")) p.command += " --max-radius " + text(max_r);
    if (gap != toUm(d.min_gap_m, g, "")) p.command += " --min-gap " + text(gap);
    if (c.robot_radius != toUm(d.robot_radius_m, g, ""))
      p.command += " --robot-radius " + text(c.robot_radius);
  }

  // Trunks span the full height; the centre sits mid-height (possibly half a millimetre).
  const Um height = c.bounds.max[2] - c.bounds.min[2];
  const double center_z = metres((c.bounds.min[2] + c.bounds.max[2]) / 2);  // micrometres: exact
  struct Trunk {
    Um x, y, r;
  };
  std::vector<Trunk> trunks;
  Rng rng(o.seed);
  for (int n = 0; n < o.count; ++n) {
    bool placed = false;
    for (int attempt = 0; attempt < o.max_tries_per_trunk && !placed; ++attempt) {
      Trunk t{};
      t.x = rng.mm(x_lo, x_hi);
      t.y = rng.mm(c.bounds.min[1], c.bounds.max[1]);
      t.r = rng.mm(min_r, max_r);
      // Surface gap >= min_gap  <=>  centre distance^2 >= (min_gap + r1 + r2)^2: exact in whole
      // millimetres (all of these are), whose squares stay far inside int64.
      placed = std::all_of(trunks.begin(), trunks.end(), [&](const Trunk& u) {
        const Um dx = (t.x - u.x) / kUmPerMm, dy = (t.y - u.y) / kUmPerMm;
        const Um need = (gap + t.r + u.r) / kUmPerMm;
        return dx * dx + dy * dy >= need * need;
      });
      if (placed) trunks.push_back(t);
    }
    if (!placed)
      fail(g, "seed " + std::to_string(o.seed) + ": could not place trunk " + std::to_string(n + 1) + " of " +
                  std::to_string(o.count) + " at least " + text(gap) + " m from the others in " +
                  std::to_string(o.max_tries_per_trunk) + " tries; lower --count or --min-gap");
  }
  for (const Trunk& t : trunks)
    p.cylinders.push_back({Vec3(metres(t.x), metres(t.y), center_z), metres(t.r), metres(height)});

  std::ostringstream desc;
  desc << "# " << o.count << " vertical trunks spanning the full height, radius uniform in "
       << range(min_r, max_r, true) << " m (whole mm),\n# centres uniform in x " << range(x_lo, x_hi, true)
       << " m, y " << range(c.bounds.min[1], c.bounds.max[1], true) << " m, at least " << text(gap)
       << " m between trunk surfaces (a trunk\n# that violates it is redrawn); robot sphere "
       << text(c.robot_radius) << " m; start near (" << c.start.str() << "), goal near (" << c.goal.str()
       << ").\n";
  finish(p, c, desc.str());
  return p;
}

}  // namespace mavplan
