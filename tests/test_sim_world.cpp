// Simulator world: YAML parsing (strict, file:line errors), the seeded forest, motion patterns,
// signed distances.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/sim/world.hpp>
#include <string>
#include <vector>

namespace {

using namespace mavplan;
using namespace mavplan::sim;

std::string worldPath(const std::string& name) {
  return std::string(MAVPLAN_SOURCE_DIR) + "/config/sim_worlds/" + name;
}

// The ConfigError message of parsing `text` as "bad.yaml" (empty if it parses).
std::string parseError(const std::string& text) {
  try {
    parseWorld(ConfigNode::parse(text, "bad.yaml"), 0);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SimWorld, ExampleWorldsLoad) {
  for (const char* name : {"empty.yaml", "forest.yaml", "forest_moving.yaml", "long_range.yaml"}) {
    SCOPED_TRACE(name);
    const World w = loadWorldFile(worldPath(name), 1);
    EXPECT_TRUE(w.ground);
  }
  const World moving = loadWorldFile(worldPath("forest_moving.yaml"), 1);
  EXPECT_EQ(moving.moving_obstacles.size(), 3u);
  const World long_range = loadWorldFile(worldPath("long_range.yaml"), 1);
  EXPECT_GE(long_range.bounds.max.x() - long_range.bounds.min.x(), 300.0);
  EXPECT_GT(long_range.static_obstacles.size(), 300u);
}

// The example worlds' movers keep clear of every trunk and of the start and goal, for any seed.
TEST(SimWorld, ExampleMoversNeverCrossATrunk) {
  for (const char* name : {"forest_moving.yaml", "long_range.yaml"}) {
    for (std::uint64_t seed : {0u, 1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      const World w = loadWorldFile(worldPath(name), seed);
      ASSERT_FALSE(w.moving_obstacles.empty());
      for (const MovingObstacle& m : w.moving_obstacles)
        for (double t = 0; t < 60.0; t += 0.25) {
          const Shape now = m.at(t);
          const double reach = now.type == Shape::Type::Box ? 0.5 * now.size_m.norm() : now.radius_m;
          for (const Shape& trunk : w.static_obstacles) {
            // Horizontal distance from the mover's centre to the trunk's surface.
            const double d = (now.center - trunk.center).head<2>().norm() - trunk.radius_m;
            ASSERT_GT(d, reach) << "mover at " << now.center.transpose() << " t " << t;
          }
        }
    }
  }
}

TEST(SimWorld, ParsesPrimitivesAndMovers) {
  const World w = parseWorld(ConfigNode::parse(R"(
bounds: {min: [0, 0, 0], max: [10, 10, 5]}
ground: false
obstacles:
  - {type: box, center: [5, 5, 1], size: [1, 2, 2]}
  - {type: sphere, center: [2, 2, 2], radius: 0.5}
  - {type: cylinder, center: [8, 8, 2], radius: 0.2, height: 4}
moving_obstacles:
  - shape: {type: sphere, radius: 0.4}
    motion: {pattern: circle, center: [5, 5, 2], radius_m: 2, speed_mps: 1, phase_deg: 90, clockwise: true}
)"),
                             0);
  EXPECT_FALSE(w.ground);
  ASSERT_EQ(w.static_obstacles.size(), 3u);
  EXPECT_EQ(w.static_obstacles[0].type, Shape::Type::Box);
  EXPECT_DOUBLE_EQ(w.static_obstacles[0].size_m.y(), 2.0);
  EXPECT_EQ(w.static_obstacles[2].type, Shape::Type::Cylinder);
  EXPECT_DOUBLE_EQ(w.static_obstacles[2].height_m, 4.0);
  ASSERT_EQ(w.moving_obstacles.size(), 1u);
  EXPECT_TRUE(w.moving_obstacles[0].motion.clockwise);
  EXPECT_TRUE(motionPosition(w.moving_obstacles[0].motion, 0.0).isApprox(Vec3(5, 7, 2), 1e-12));
}

TEST(SimWorld, BadYamlNamesFileLineAndKey) {
  const std::string bounds = "bounds: {min: [0, 0, 0], max: [10, 10, 5]}\n";
  {
    const std::string e =
        parseError(bounds + "obstacles:\n  - {type: box, center: [1, 1, 1], size: [1, 1, 1], colour: red}\n");
    EXPECT_NE(e.find("bad.yaml:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("colour"), std::string::npos) << e;
  }
  {
    const std::string e = parseError(bounds + "obstacles:\n  - {type: cone, center: [1, 1, 1]}\n");
    EXPECT_NE(e.find("bad.yaml:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("cylinder"), std::string::npos) << e;  // lists the accepted types
  }
  {
    const std::string e =
        parseError(bounds + "obstacles:\n  - {type: sphere, center: [1, 1, 1], radius: -1}\n");
    EXPECT_NE(e.find("bad.yaml:3:"), std::string::npos) << e;
  }
  {
    const std::string e = parseError(bounds +
                                     "moving_obstacles:\n  - shape: {type: sphere, radius: 1}\n    motion: "
                                     "{pattern: zigzag, speed_mps: 1}\n");
    EXPECT_NE(e.find("bad.yaml:4:"), std::string::npos) << e;
  }
  {
    const std::string e = parseError(bounds +
                                     "moving_obstacles:\n  - shape: {type: sphere, radius: 1}\n    motion: "
                                     "{pattern: line, from: [0, 0, 1], speed_mps: 1}\n");
    EXPECT_NE(e.find("to"), std::string::npos) << e;
  }
  {
    const std::string e = parseError(
        "bounds: {min: [0, 0, 0], max: [10, 10, 5]}\nforests:\n  - {area: {min: [0, 0], max: [1, 1]}, "
        "density_per_m2: 5, min_gap_m: 2}\n");
    EXPECT_NE(e.find("bad.yaml:3:"), std::string::npos) << e;
    EXPECT_NE(e.find("could not place"), std::string::npos) << e;
  }
  EXPECT_NE(parseError("obstacles: []\n").find("bounds"), std::string::npos);
  EXPECT_NE(parseError(bounds + "grond: true\n").find("bad.yaml:2:"), std::string::npos);
  EXPECT_EQ(parseError(bounds), "");

  // From a file: the path and line.
  const std::string path =
      std::string(MAVPLAN_TEST_DATA_DIR) + "/sim_bad_world_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << bounds << "ground: maybe\n";
  try {
    loadWorldFile(path, 0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2:"), std::string::npos) << e.what();
  }
}

TEST(SimWorld, ForestIsSeededAndRespectsKeepOutAndGap) {
  ForestSpec f;
  f.min_x = 0;
  f.max_x = 20;
  f.min_y = -5;
  f.max_y = 5;
  f.density_per_m2 = 0.2;
  f.min_radius_m = 0.1;
  f.max_radius_m = 0.3;
  f.min_height_m = 3;
  f.max_height_m = 6;
  f.min_gap_m = 0.8;
  f.keep_out = {{0, 0, 2.0}};
  const auto a = generateForest(f, 7), b = generateForest(f, 7), c = generateForest(f, 8);
  ASSERT_EQ(a.size(), 40u);  // round(0.2 * 200)
  ASSERT_EQ(b.size(), a.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].center, b[i].center);
    EXPECT_EQ(a[i].radius_m, b[i].radius_m);
    differs = differs || a[i].center != c[i].center;
    EXPECT_EQ(a[i].type, Shape::Type::Cylinder);
    EXPECT_GE(a[i].radius_m, 0.1);
    EXPECT_LE(a[i].radius_m, 0.3);
    EXPECT_GE(a[i].height_m, 3.0);
    EXPECT_LE(a[i].height_m, 6.0);
    EXPECT_NEAR(a[i].center.z(), a[i].height_m / 2, 1e-12);  // stands on the ground
    EXPECT_GE(std::hypot(a[i].center.x(), a[i].center.y()), 2.0 + a[i].radius_m);
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GE((a[i].center - a[j].center).head<2>().norm(), a[i].radius_m + a[j].radius_m + 0.8);
  }
  EXPECT_TRUE(differs);

  // Through YAML: same seed, same world.
  const World w1 = loadWorldFile(worldPath("forest.yaml"), 3),
              w2 = loadWorldFile(worldPath("forest.yaml"), 3);
  ASSERT_EQ(w1.static_obstacles.size(), w2.static_obstacles.size());
  for (std::size_t i = 0; i < w1.static_obstacles.size(); ++i)
    EXPECT_EQ(w1.static_obstacles[i].center, w2.static_obstacles[i].center);
}

TEST(SimWorld, LineBouncesBetweenItsEnds) {
  Motion m;
  m.pattern = Motion::Pattern::Line;
  m.points = {Vec3(0, 0, 2), Vec3(10, 0, 2)};
  m.speed_mps = 2.0;
  EXPECT_TRUE(motionPosition(m, 0.0).isApprox(Vec3(0, 0, 2)));
  EXPECT_TRUE(motionPosition(m, 2.5).isApprox(Vec3(5, 0, 2)));
  EXPECT_TRUE(motionPosition(m, 5.0).isApprox(Vec3(10, 0, 2)));
  EXPECT_TRUE(motionPosition(m, 6.0).isApprox(Vec3(8, 0, 2)));   // on the way back
  EXPECT_TRUE(motionPosition(m, 10.0).isApprox(Vec3(0, 0, 2)));  // back at the start
  EXPECT_TRUE(motionPosition(m, 11.0).isApprox(Vec3(2, 0, 2)));
  m.time_offset_s = 1.0;
  EXPECT_TRUE(motionPosition(m, 0.0).isApprox(Vec3(2, 0, 2)));
}

TEST(SimWorld, WaypointsLoopAndCircle) {
  Motion m;
  m.pattern = Motion::Pattern::Waypoints;
  m.points = {Vec3(0, 0, 1), Vec3(4, 0, 1), Vec3(4, 3, 1)};  // perimeter 4 + 3 + 5 = 12
  m.speed_mps = 1.0;
  EXPECT_TRUE(motionPosition(m, 2.0).isApprox(Vec3(2, 0, 1)));
  EXPECT_TRUE(motionPosition(m, 5.5).isApprox(Vec3(4, 1.5, 1)));
  EXPECT_TRUE(motionPosition(m, 9.5).isApprox(Vec3(2, 1.5, 1)));  // halfway down the diagonal home
  EXPECT_TRUE(motionPosition(m, 14.0).isApprox(Vec3(2, 0, 1)));   // second lap

  Motion c;
  c.pattern = Motion::Pattern::Circle;
  c.center = Vec3(1, 1, 3);
  c.radius_m = 2.0;
  c.speed_mps = 3.14159265358979323846;  // a quarter turn per second
  EXPECT_TRUE(motionPosition(c, 0.0).isApprox(Vec3(3, 1, 3)));
  EXPECT_TRUE(motionPosition(c, 1.0).isApprox(Vec3(1, 3, 3)));
  EXPECT_TRUE(motionPosition(c, 2.0).isApprox(Vec3(-1, 1, 3)));
  c.clockwise = true;
  EXPECT_TRUE(motionPosition(c, 1.0).isApprox(Vec3(1, -1, 3)));
}

TEST(SimWorld, SignedDistances) {
  Shape box;
  box.type = Shape::Type::Box;
  box.center = Vec3(0, 0, 0);
  box.size_m = Vec3(2, 4, 6);
  EXPECT_NEAR(signedDistance(box, Vec3(3, 0, 0)), 2.0, 1e-12);
  EXPECT_NEAR(signedDistance(box, Vec3(0, 0, 0)), -1.0, 1e-12);
  EXPECT_NEAR(signedDistance(box, Vec3(2, 3, 0)), std::sqrt(2.0), 1e-12);  // off a vertical edge
  Shape sphere;
  sphere.type = Shape::Type::Sphere;
  sphere.center = Vec3(1, 1, 1);
  sphere.radius_m = 1;
  EXPECT_NEAR(signedDistance(sphere, Vec3(1, 1, 4)), 2.0, 1e-12);
  Shape cyl;
  cyl.type = Shape::Type::Cylinder;
  cyl.center = Vec3(0, 0, 2);
  cyl.radius_m = 0.5;
  cyl.height_m = 4;
  EXPECT_NEAR(signedDistance(cyl, Vec3(2, 0, 2)), 1.5, 1e-12);
  EXPECT_NEAR(signedDistance(cyl, Vec3(0, 0, 5)), 1.0, 1e-12);               // above the top cap
  EXPECT_NEAR(signedDistance(cyl, Vec3(1.5, 0, 5)), std::sqrt(2.0), 1e-12);  // off the rim
  EXPECT_NEAR(signedDistance(cyl, Vec3(0.25, 0, 2)), -0.25, 1e-12);
}

}  // namespace

namespace {
using namespace mavplan;
using namespace mavplan::sim;

std::vector<std::string> familyWorlds() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(worldPath("families")))
    if (e.path().extension() == ".yaml") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Every mover's track over the first 120 s, sampled each 0.5 s: what a seed decides.
std::vector<Vec3> tracks(const World& w) {
  std::vector<Vec3> out;
  for (const MovingObstacle& m : w.moving_obstacles)
    for (double t = 0; t <= 120; t += 0.5) out.push_back(motionPosition(m.motion, t));
  return out;
}

TEST(SimEncounters, EachFamilyIsDeterministicPerSeedAndSeedsDiffer) {
  const auto files = familyWorlds();
  ASSERT_GE(files.size(), 18u) << "tools/families.py writes them";
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const World a = loadWorldFile(f, 7), b = loadWorldFile(f, 7), c = loadWorldFile(f, 8);
    ASSERT_FALSE(a.moving_obstacles.empty());
    EXPECT_EQ(tracks(a), tracks(b));
    EXPECT_EQ(a.static_obstacles.size(), b.static_obstacles.size());
    EXPECT_NE(tracks(a), tracks(c));
  }
}

TEST(SimEncounters, ACrossingMoverMeetsTheRouteWhenTheVehicleIsDue) {
  const World w = parseWorld(ConfigNode::parse(R"(
bounds: {min: [-5, -15, 0], max: [55, 15, 12]}
encounters:
  - {family: crossing, route: {from: [0, 0, 2], to: [50, 0, 2]}, vehicle_speed_mps: 2.0, start_delay_s: 5,
     at_m: [20, 20], angle_deg: [60, 60], timing_s: [0, 0], speed_mps: [1, 1]}
  - {family: head_on, route: {from: [0, 0, 2], to: [50, 0, 2]}, at_m: 30, lateral_m: 0, timing_s: 0, speed_mps: 2}
  - {family: occluded, route: {from: [0, 0, 2], to: [50, 0, 2]}, at_m: 10}
)",
                                               "enc.yaml"),
                             3);
  ASSERT_EQ(w.moving_obstacles.size(), 3u);
  // At (20, 0, 2) at 5 + 20 / 2 = 15 s, heading 60° off the route.
  const Motion& crossing = w.moving_obstacles[0].motion;
  EXPECT_NEAR((motionPosition(crossing, 15.0) - Vec3(20, 0, 2)).norm(), 0.0, 1e-9);
  const Vec3 d = motionPosition(crossing, 15.1) - motionPosition(crossing, 15.0);
  EXPECT_NEAR(std::abs(d.y()) / d.norm(), std::sin(M_PI / 3), 1e-6);
  // Head-on: on the route at 30 m at 4 + 30 / 1.5 = 24 s, coming towards the start.
  const Motion& head_on = w.moving_obstacles[1].motion;
  EXPECT_NEAR((motionPosition(head_on, 24.0) - Vec3(30, 0, 2)).norm(), 0.0, 1e-9);
  EXPECT_LT(motionPosition(head_on, 24.1).x(), 30.0);
  // Occluded: a wide trunk 2.5 m from the meeting point on the mover's line.
  ASSERT_EQ(w.static_obstacles.size(), 1u);
  EXPECT_NEAR(w.static_obstacles[0].radius_m, 0.6, 1e-12);
}

TEST(SimEncounters, BadEntriesNameTheKey) {
  EXPECT_NE(
      parseError("bounds: {min: [0, 0, 0], max: [1, 1, 1]}\nencounters:\n  - {family: swarm, route: {from: "
                 "[0, 0, 2], to: [5, 0, 2]}}\n")
          .find("swarm"),
      std::string::npos);
  EXPECT_NE(parseError(
                "bounds: {min: [0, 0, 0], max: [1, 1, 1]}\nencounters:\n  - {family: crossing, route: {from: "
                "[0, 0, 2], to: [5, 0, 2]}, speed_mps: [2, 1]}\n")
                .find("speed_mps"),
            std::string::npos);
  EXPECT_NE(parseError(
                "bounds: {min: [0, 0, 0], max: [1, 1, 1]}\nencounters:\n  - {family: crossing, route: {from: "
                "[0, 0, 2], to: [0, 0, 2]}}\n")
                .find("1 m"),
            std::string::npos);
}
}  // namespace
