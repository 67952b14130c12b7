// Seeded world generators and `mavplan generate`: determinism, the documented distributions,
// free start/goal (checked by FCL and by the analytic oracle), loadability, and that the
// committed benchmark worlds still match what the generators produce.
#include <mavplan/world.hpp>
#include <mavplan/world_generator.hpp>
#include <mavplan/world_loader.hpp>

#include "analytic_world.hpp"
#include "test_helpers.hpp"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

namespace {

using mavplan::BoxesOptions;
using mavplan::ConfigError;
using mavplan::FclWorld;
using mavplan::ForestOptions;
using mavplan::GeneratedProblem;
using mavplan::PlanningProblem;
using mavplan::RobotBody;
using mavplan::Vec3;

GeneratedProblem boxes(std::uint64_t seed) {
  BoxesOptions o;
  o.seed = seed;
  return mavplan::generateBoxes(o);
}

GeneratedProblem forest(std::uint64_t seed) {
  ForestOptions o;
  o.seed = seed;
  return mavplan::generateForest(o);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

using mavplan::test::CliRun;
using mavplan::test::runCli;

// Start and goal must be inside the bounds and free by FCL (the loaded world) and by the
// independent oracle reading the same file.
void expectQueryFree(const GeneratedProblem& g, const std::string& file) {
  const std::string path = mavplan::test::writeTestFile(file, g.yaml);
  const mavplan::PlanningProblem p = mavplan::loadProblem(path);
  const auto truth = mavplan::test::AnalyticWorld::fromProblemFile(path);
  for (const Vec3& q : {p.start, p.goal}) {
    EXPECT_TRUE(p.world.bounds.contains(q)) << file << ": " << q.transpose();
    EXPECT_TRUE(p.world.obstacles->isFree(q, p.robot)) << file << ": " << q.transpose();
    EXPECT_GT(truth.clearance(q, p.robot), 0.0) << file << ": " << q.transpose();
  }
}

}  // namespace

TEST(WorldGenerator, SameSeedGivesIdenticalTextAndDifferentSeedsDiffer) {
  EXPECT_EQ(boxes(5).yaml, boxes(5).yaml);
  EXPECT_EQ(forest(5).yaml, forest(5).yaml);
  EXPECT_NE(boxes(5).yaml, boxes(6).yaml);
  EXPECT_NE(forest(5).yaml, forest(6).yaml);
}

TEST(WorldGenerator, BoxesFollowTheTable1Setting) {
  for (std::uint64_t seed : {0, 1, 2, 41}) {
    const GeneratedProblem g = boxes(seed);
    EXPECT_EQ(g.generator, "boxes");
    EXPECT_EQ(g.command, "mavplan generate boxes --seed " + std::to_string(seed));
    EXPECT_TRUE(g.cylinders.empty());
    ASSERT_EQ(g.boxes.size(), 60u);
    EXPECT_EQ(g.bounds.min, Vec3(0, 0, 0));
    EXPECT_EQ(g.bounds.max, Vec3(10, 10, 10));
    EXPECT_EQ(g.resolution_m, 0.1);
    EXPECT_EQ(g.robot.shape, RobotBody::Shape::Sphere);
    EXPECT_EQ(g.robot.radius_m, 0.3);
    EXPECT_EQ(g.nominal_start, Vec3(0, 0, 0));
    EXPECT_EQ(g.nominal_goal, Vec3(8.9, 9.9, 9.9));
    double smallest = 1.0, largest = 0.0;
    for (const auto& b : g.boxes) {
      EXPECT_TRUE(g.bounds.contains(b.center)) << b.center.transpose();
      for (int i = 0; i < 3; ++i) {
        EXPECT_GE(b.size_m[i], 0.2);
        EXPECT_LT(b.size_m[i], 1.0);  // half-open: every box is under 1 m
        smallest = std::min(smallest, b.size_m[i]);
        largest = std::max(largest, b.size_m[i]);
      }
    }
    // 180 draws spread over the range, not stuck at one end (a broken mapping would be).
    EXPECT_LT(smallest, 0.3);
    EXPECT_GT(largest, 0.9);
  }
}

TEST(WorldGenerator, ForestTrunksKeepTheMinimumGap) {
  for (std::uint64_t seed : {0, 1, 2, 41}) {
    const GeneratedProblem g = forest(seed);
    EXPECT_TRUE(g.boxes.empty());
    ASSERT_EQ(g.cylinders.size(), 30u);
    for (std::size_t i = 0; i < g.cylinders.size(); ++i) {
      const auto& t = g.cylinders[i];
      EXPECT_GE(t.radius_m, 0.1);
      EXPECT_LE(t.radius_m, 0.25);
      EXPECT_GE(t.center.x(), 1.5);
      EXPECT_LE(t.center.x(), 8.5);
      EXPECT_GE(t.center.y(), 0.0);
      EXPECT_LE(t.center.y(), 10.0);
      EXPECT_EQ(t.center.z(), 2.5);
      EXPECT_EQ(t.height_m, 5.0);  // full height: the way through is between trunks
      for (std::size_t j = 0; j < i; ++j) {
        const auto& u = g.cylinders[j];
        const double gap = (t.center - u.center).head<2>().norm() - t.radius_m - u.radius_m;
        EXPECT_GE(gap, 0.9 - 1e-9) << "trunks " << j << " and " << i << " of seed " << seed;
      }
    }
  }
}

TEST(WorldGenerator, StartAndGoalAreFreeAndInBounds) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    expectQueryFree(boxes(seed), "gen_boxes_" + std::to_string(seed) + ".yaml");
    expectQueryFree(forest(seed), "gen_forest_" + std::to_string(seed) + ".yaml");
  }
  // A crowded variant, where the nominal points are sometimes occupied: free after nudging.
  int nudged = 0;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    BoxesOptions o;
    o.seed = seed;
    o.count = 600;
    const GeneratedProblem g = mavplan::generateBoxes(o);
    nudged += (g.start != g.nominal_start) + (g.goal != g.nominal_goal);
    if (g.start != g.nominal_start) {
      EXPECT_CONTAINS(g.yaml, "# The start was moved from (0, 0, 0)");
    }
    expectQueryFree(g, "gen_crowded_" + std::to_string(seed) + ".yaml");
  }
  EXPECT_GT(nudged, 0);  // the case above really was exercised
}

TEST(WorldGenerator, GeneratedTextLoadsAsTheSameProblem) {
  for (const GeneratedProblem& g : {boxes(3), forest(3)}) {
    const std::string path = mavplan::test::writeTestFile("gen_load_" + g.generator + ".yaml", g.yaml);
    const mavplan::PlanningProblem p = mavplan::loadProblem(path);
    EXPECT_EQ(p.world.obstacles->obstacleCount(), g.boxes.size() + g.cylinders.size());
    EXPECT_EQ(p.world.bounds.min, g.bounds.min);
    EXPECT_EQ(p.world.bounds.max, g.bounds.max);
    EXPECT_EQ(p.world.obstacles->resolution_m(), g.resolution_m);
    EXPECT_EQ(p.robot.radius_m, g.robot.radius_m);
    // Exactly equal, not merely close: the structs hold the values the text parses to.
    EXPECT_EQ(p.start, g.start);
    EXPECT_EQ(p.goal, g.goal);
    const auto truth = mavplan::test::AnalyticWorld::fromProblemFile(path);
    FclWorld direct(g.resolution_m);
    mavplan::addObstacles(direct, g);
    for (const Vec3& q : {Vec3(5, 5, 2.5), Vec3(3.3, 7.1, 1.0), g.start, g.goal})
      EXPECT_EQ(direct.clearance(q, g.robot), p.world.obstacles->clearance(q, g.robot));
    EXPECT_EQ(truth.size(), g.boxes.size() + g.cylinders.size());
    // Header: generator, seed and the regenerating command.
    EXPECT_CONTAINS(g.yaml, "`" + g.generator + "` world generator, seed 3");
    EXPECT_CONTAINS(g.yaml, "# Regenerate with: mavplan generate " + g.generator + " --seed 3\n");
  }
}

TEST(WorldGenerator, NudgeMovesToTheNearestFreeLatticePoint) {
  // A 1 m cube centred on the nominal point: the nearest free lattice points are straight out
  // through a face, 0.5 + 0.3 (radius) + 1 mm away, i.e. 0.9 m on the 0.1 m lattice.
  FclWorld world(0.1);
  world.addBox(Vec3(5, 5, 5), Vec3(1, 1, 1));
  const mavplan::Aabb bounds{Vec3(0, 0, 0), Vec3(10, 10, 10)};
  const RobotBody body = RobotBody::sphere(0.3);
  const Vec3 p = mavplan::nudgeToFree(world, bounds, Vec3(5, 5, 5), body, 0.1, 3.0, "start");
  EXPECT_NEAR((p - Vec3(5, 5, 5)).norm(), 0.9, 1e-12);
  EXPECT_EQ(p, Vec3(4.1, 5, 5));  // ties go to the lexicographically smallest offset (-9, 0, 0)
  EXPECT_TRUE(world.isFree(p, body));
  // Free already: unchanged. Outside the bounds is never chosen, even when nearer.
  EXPECT_EQ(mavplan::nudgeToFree(world, bounds, Vec3(1, 1, 1), body, 0.1, 3.0, "start"), Vec3(1, 1, 1));
  // On the x = 0 face: 0.6 + 0.3 + 1 mm rounds up to 1.0 m. Offset (-10, 0, 0) ties first but
  // is outside the bounds, so (0, -10, 0) wins.
  world.addBox(Vec3(0, 5, 5), Vec3(1.2, 1.2, 1.2));
  EXPECT_EQ(mavplan::nudgeToFree(world, bounds, Vec3(0, 5, 5), body, 0.1, 3.0, "goal"), Vec3(0, 4, 5));
  // Nothing free within reach: a clear error naming what was being placed.
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>(
                      [&] { mavplan::nudgeToFree(world, bounds, Vec3(5, 5, 5), body, 0.1, 0.5, "goal"); }),
                  "goal (5, 5, 5)");
}

TEST(WorldGenerator, InvalidOptionsAreConfigErrors) {
  BoxesOptions b;
  b.min_size_m = 0.5;
  b.max_size_m = 0.5;
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([&] { mavplan::generateBoxes(b); }), "max_size_m");
  b = BoxesOptions();
  b.min_size_m = 0.2005;  // not a whole millimetre: the output could not be exact
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([&] { mavplan::generateBoxes(b); }), "millimetres");
  b = BoxesOptions();
  b.count = -1;
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([&] { mavplan::generateBoxes(b); }), "count");
  b = BoxesOptions();
  b.start = Vec3(-1, 0, 0);
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([&] { mavplan::generateBoxes(b); }),
                  "outside the bounds");
  ForestOptions f;
  f.count = 200;  // cannot fit with a 0.9 m gap: bounded tries, then a clear error
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([&] { mavplan::generateForest(f); }),
                  "could not place");
  f = ForestOptions();
  f.min_radius_m = 0.3;
  f.max_radius_m = 0.2;
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([&] { mavplan::generateForest(f); }), "max_radius_m");
}

TEST(WorldGenerator, NonDefaultOptionsAppearInTheCommand) {
  ForestOptions f;
  f.seed = 4;
  f.count = 12;
  f.min_gap_m = 1.25;
  EXPECT_EQ(mavplan::generateForest(f).command, "mavplan generate forest --seed 4 --count 12 --min-gap 1.25");
  f.start = Vec3(0.5, 4, 2.5);  // not a CLI flag: no command can claim to regenerate it
  const GeneratedProblem g = mavplan::generateForest(f);
  EXPECT_TRUE(g.command.empty());
  EXPECT_CONTAINS(g.yaml, "no command regenerates it");
}

TEST(WorldGenerator, ALongerForestStretchesBoundsTrunksAndGoal) {
  ForestOptions f = mavplan::forestOfLength(20.0);
  f.seed = 3;
  f.count = 40;
  f.min_gap_m = 1.3;
  const GeneratedProblem g = mavplan::generateForest(f);
  EXPECT_EQ(g.command, "mavplan generate forest --seed 3 --length 20 --count 40 --min-gap 1.3");
  EXPECT_EQ(g.bounds.max, Vec3(20, 10, 5));
  EXPECT_NEAR(g.goal.x(), 19.5, 0.5);  // (nudged to a free point at most a few cm away)
  double far = 0.0;
  for (const auto& c : g.cylinders) {
    EXPECT_GE(c.center.x(), 1.5);
    EXPECT_LE(c.center.x(), 18.5);
    far = std::max(far, c.center.x());
  }
  EXPECT_GT(far, 10.0) << "trunks fill the longer band";
  EXPECT_CONTAINS(mavplan::test::messageOf<ConfigError>([] { mavplan::forestOfLength(3.0); }), "--length");
  EXPECT_EQ(mavplan::generateForest(f).yaml, g.yaml) << "deterministic";
  const CliRun run = runCli("generate forest --seed 3 --length 20 --count 40 --min-gap 1.3");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out, g.yaml);
  EXPECT_EQ(runCli("generate forest --seed 3 --length 3").status, 2);
}

// Regression: the committed benchmark worlds are exactly what the generators give now.
TEST(WorldGenerator, CommittedBenchmarkWorldsMatchTheGenerators) {
  const std::string dir = mavplan::test::sourceConfig("bench/worlds/");
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const std::string n = (seed < 10 ? "0" : "") + std::to_string(seed);
    EXPECT_EQ(readFile(dir + "table1_boxes_" + n + ".yaml"), boxes(seed).yaml)
        << "table1_boxes_" << n << ".yaml drifted; regenerate per config/bench/worlds/README.md";
    EXPECT_EQ(readFile(dir + "forest_" + n + ".yaml"), forest(seed).yaml)
        << "forest_" << n << ".yaml drifted; regenerate per config/bench/worlds/README.md";
  }
}

TEST(GenerateCli, PrintsTheGeneratorsTextOrWritesItToOut) {
  CliRun run = runCli("generate boxes --seed 7");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.out, boxes(7).yaml);
  const std::string out = std::string(MAVPLAN_TEST_DATA_DIR) + "/gen_cli_forest.yaml";
  std::remove(out.c_str());
  run = runCli("generate forest --seed 7 --count 12 --min-gap 1.25 --out " + out);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_TRUE(run.out.empty());
  ForestOptions f;
  f.seed = 7;
  f.count = 12;
  f.min_gap_m = 1.25;
  EXPECT_EQ(readFile(out), mavplan::generateForest(f).yaml);
}

TEST(GenerateCli, BadArgumentsExitTwoWithAMessage) {
  const std::pair<const char*, const char*> cases[] = {
      {"generate", "boxes or forest"},
      {"generate boxes", "--seed"},
      {"generate boxes --seed -1", "whole number"},
      {"generate boxes --seed x", "whole number"},
      {"generate trees --seed 1", "trees"},
      {"generate boxes --seed 1 --min-gap 1", "--min-gap"},  // a forest-only flag
      {"generate boxes --seed 1 --min-size 0.8 --max-size 0.5", "max_size_m"},
      {"generate forest --seed 1 --count 500", "could not place"},
      {"generate boxes --seed 1 --out /nonexistent/dir/x.yaml", "cannot write"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun run = runCli(args);
    EXPECT_EQ(run.status, 2) << args << "\n" << run.out << run.err;
    EXPECT_CONTAINS(run.err, message);
  }
}

// `--format bt`: the primitives rasterised into an OctoMap beside the YAML, which loads into a
// voxel world that contains every trunk, with a box robot free at its start and goal.
TEST(GenerateCli, VoxelExportWritesAnOctoMapThatCoversThePrimitives) {
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/gen_voxels";
  std::filesystem::create_directories(dir);
  const std::string yaml = dir + "/f.yaml", bt = dir + "/f.bt";
  std::remove(bt.c_str());
  CliRun run = runCli(
      "generate forest --seed 3 --count 12 --min-gap 1.3 --format bt --robot-box 1 1 0.8 --out " + yaml);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_CONTAINS(run.err, "occupied voxels");
  const std::string text = readFile(yaml);
  EXPECT_CONTAINS(text,
                  "# Regenerate with: mavplan generate forest --seed 3 --count 12 --min-gap 1.3 --format bt "
                  "--robot-box 1 1 0.8 --out f.yaml\n");
  EXPECT_CONTAINS(text, "  octomap: f.bt\n");
  const PlanningProblem p = mavplan::loadProblem(yaml);
  ASSERT_EQ(p.robot.shape, RobotBody::Shape::Box);
  EXPECT_EQ(p.robot.size_m, Vec3(1, 1, 0.8));
  EXPECT_TRUE(p.world.obstacles->isFree(p.start, p.robot));
  EXPECT_TRUE(p.world.obstacles->isFree(p.goal, p.robot));
  ForestOptions f;
  f.seed = 3;
  f.count = 12;
  f.min_gap_m = 1.3;
  const GeneratedProblem g = mavplan::generateForest(f);
  FclWorld trunks(0.1);
  mavplan::addObstacles(trunks, g);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0;
  for (int i = 0; i < 20000; ++i) {  // every point of a trunk lies in an occupied voxel
    const Vec3 q = g.bounds.min + (g.bounds.max - g.bounds.min).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    if (trunks.isFree(q, RobotBody::sphere(1e-9))) continue;
    ++inside;
    ASSERT_FALSE(p.world.obstacles->isFree(q, RobotBody::sphere(1e-9))) << q.transpose();
  }
  EXPECT_GT(inside, 100);
  // Deterministic: the same command writes the same bytes.
  const std::string first_bt = readFile(bt);
  ASSERT_EQ(
      runCli("generate forest --seed 3 --count 12 --min-gap 1.3 --format bt --robot-box 1 1 0.8 --out " +
             yaml)
          .status,
      0);
  EXPECT_EQ(readFile(bt), first_bt);
  EXPECT_EQ(readFile(yaml), text);
}

TEST(GenerateCli, VoxelExportNeedsOutAndRobotBoxNeedsIt) {
  const std::pair<const char*, const char*> cases[] = {
      {"generate forest --seed 1 --format bt", "--out"},
      {"generate forest --seed 1 --robot-box 1 1 1", "--format bt"},
      {"generate forest --seed 1 --format png --out x.yaml", "--format"},
      {"generate forest --seed 1 --format bt --robot-box 1 1 --out x.yaml", "--robot-box"},
      {"generate forest --seed 1 --format bt --robot-box 1 -1 1 --out x.yaml", "--robot-box"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun run = runCli(args);
    EXPECT_EQ(run.status, 2) << args << "\n" << run.out << run.err;
    EXPECT_CONTAINS(run.err, message);
  }
}

// Regression: the committed voxel benchmark worlds (tools/voxel_worlds.sh) are what the CLI
// writes now, byte for byte, and each FCL twin differs only in its collision mode.
TEST(GenerateCli, CommittedVoxelWorldsMatchTheExport) {
  const std::string committed = mavplan::test::sourceConfig("bench/worlds/voxel/");
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/gen_voxel_worlds";
  std::filesystem::create_directories(dir);
  for (int seed = 0; seed < 20; ++seed) {
    const std::string name = std::string("forest_box_") + (seed < 10 ? "0" : "") + std::to_string(seed);
    const CliRun run = runCli("generate forest --seed " + std::to_string(seed) +
                              " --count 20 --min-gap 1.3 --format bt --robot-box 1 1 0.8 --out " + dir + "/" +
                              name + ".yaml");
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(readFile(dir + "/" + name + ".yaml"), readFile(committed + name + ".yaml"))
        << name << ".yaml drifted; regenerate with tools/voxel_worlds.sh";
    EXPECT_EQ(readFile(dir + "/" + name + ".bt"), readFile(committed + name + ".bt"))
        << name << ".bt drifted; regenerate with tools/voxel_worlds.sh";
    const std::string twin = readFile(committed + "fcl/" + name + ".yaml");
    EXPECT_CONTAINS(twin, "  voxel_collision: fcl\n  octomap: ../" + name + ".bt\n");
  }
}

// Regression: the rasterised twins of the Table 1 and forest worlds (tools/sphere_grid_worlds.sh)
// are what the CLI writes now, byte for byte.
TEST(GenerateCli, CommittedSphereGridWorldsMatchTheExport) {
  const std::string committed = mavplan::test::sourceConfig("bench/worlds/sphere_grid/");
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/gen_sphere_grid_worlds";
  std::filesystem::create_directories(dir);
  for (int seed = 0; seed < 10; ++seed) {
    for (const std::string kind : {"boxes", "forest"}) {
      const std::string name = (kind == "boxes" ? "table1_boxes_0" : "forest_0") + std::to_string(seed);
      const CliRun run = runCli("generate " + kind + " --seed " + std::to_string(seed) +
                                " --format bt --out " + dir + "/" + name + ".yaml");
      ASSERT_EQ(run.status, 0) << run.err;
      EXPECT_EQ(readFile(dir + "/" + name + ".yaml"), readFile(committed + name + ".yaml"))
          << name << ".yaml drifted; regenerate with tools/sphere_grid_worlds.sh";
      EXPECT_EQ(readFile(dir + "/" + name + ".bt"), readFile(committed + name + ".bt"))
          << name << ".bt drifted; regenerate with tools/sphere_grid_worlds.sh";
    }
  }
}
