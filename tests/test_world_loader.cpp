// World and problem files: every obstacle kind, relative paths, strict errors that name the file,
// line and key, and the shipped example problems (loadable, solvable, not trivial).
#include "analytic_world.hpp"
#include "test_helpers.hpp"

#include <mavplan/world_loader.hpp>

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <array>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace mavplan {
namespace {

namespace fs = std::filesystem;

// A fresh directory under MAVPLAN_TEST_DATA_DIR for one test.
std::string testDir(const std::string& name) {
  const fs::path dir = fs::path(MAVPLAN_TEST_DATA_DIR) / "world_loader" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string writeFile(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// An OctoMap with occupied voxels [1.0, 1.2)^3 (resolution 0.1) and one free-observed voxel.
octomap::OcTree smallTree() {
  octomap::OcTree tree(0.1);
  for (float x : {1.05f, 1.15f})
    for (float y : {1.05f, 1.15f})
      for (float z : {1.05f, 1.15f}) tree.updateNode(octomap::point3d(x, y, z), true);
  tree.updateNode(octomap::point3d(3.05f, 3.05f, 3.05f), false);
  tree.updateInnerOccupancy();
  return tree;
}

std::string pcdText(const std::vector<std::array<const char*, 3>>& points) {
  std::ostringstream out;
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      << "COUNT 1 1 1\nWIDTH " << points.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << points.size() << "\nDATA ascii\n";
  for (const auto& p : points) out << p[0] << " " << p[1] << " " << p[2] << "\n";
  return out.str();
}

// 1-based line of the first line of `text` containing `needle`.
int lineOf(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  ADD_FAILURE() << "no line with '" << needle << "'";
  return -1;
}

const RobotBody kTiny = RobotBody::sphere(0.01);

// ---- Loading.

TEST(WorldLoader, LoadsEveryObstacleKindWithPathsRelativeToTheFile) {
  const std::string dir = testDir("all_kinds");
  fs::create_directories(dir + "/maps");
  ASSERT_TRUE(smallTree().writeBinary(dir + "/maps/small.bt"));
  writeFile(dir + "/clouds/cloud.pcd",
            pcdText({{"5.05", "5.05", "5.05"}, {"nan", "nan", "nan"}, {"6.05", "6.05", "6.05"}}));
  const std::string text =
      "bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n"
      "resolution_m: 0.2\n"
      "obstacles:\n"
      "  - {type: box, center: [8, 8, 8], size: [1, 1, 1]}\n"
      "  - {type: sphere, center: [2, 8, 2], radius: 0.5}\n"
      "  - {type: cylinder, center: [8, 2, 2], radius: 0.5, height: 2}\n"
      "octomap: maps/small.bt\n"
      "point_cloud: {file: clouds/cloud.pcd, resolution_m: 0.1}\n";
  const std::string path = writeFile(dir + "/worlds/../world.yaml", text);

  // Loaded from another working directory: paths must be relative to the file, not the cwd.
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const LoadedWorld world = loadWorldFile(path);
  fs::current_path(cwd);

  EXPECT_EQ(world.source, path);
  EXPECT_EQ(world.bounds.min, Vec3(0, 0, 0));
  EXPECT_EQ(world.bounds.max, Vec3(10, 10, 10));
  ASSERT_TRUE(world.obstacles);
  EXPECT_DOUBLE_EQ(world.obstacles->resolution_m(), 0.2);
  EXPECT_EQ(world.obstacles->obstacleCount(), 5u);
  const FclWorld& w = *world.obstacles;
  EXPECT_FALSE(w.isFree(Vec3(8.45, 8, 8), kTiny));
  EXPECT_TRUE(w.isFree(Vec3(8.52, 8, 8), kTiny));
  EXPECT_FALSE(w.isFree(Vec3(2, 8, 2.45), kTiny));
  EXPECT_FALSE(w.isFree(Vec3(8, 2.45, 2.95), kTiny));
  EXPECT_TRUE(w.isFree(Vec3(8, 2, 3.05), kTiny));
  EXPECT_FALSE(w.isFree(Vec3(1.15, 1.15, 1.15), kTiny));  // octomap
  EXPECT_TRUE(w.isFree(Vec3(3.05, 3.05, 3.05), kTiny));   // observed free
  EXPECT_FALSE(w.isFree(Vec3(5.05, 5.05, 5.05), kTiny));  // cloud voxels
  EXPECT_FALSE(w.isFree(Vec3(6.05, 6.05, 6.05), kTiny));
  EXPECT_TRUE(w.isFree(Vec3(5.55, 5.55, 5.55), kTiny));
  // Obstacle names point back into the file.
  const auto names = w.collidingObstacles(Vec3(8, 8, 8), kTiny);
  ASSERT_EQ(names.size(), 1u);
  EXPECT_CONTAINS(names[0], "box");
  EXPECT_CONTAINS(names[0], "obstacles[0]");
  EXPECT_CONTAINS(names[0], "world.yaml:4");
}

TEST(WorldLoader, ReadsFullOctomapFilesAndRejectsOtherTreeTypes) {
  const std::string dir = testDir("ot");
  ASSERT_TRUE(smallTree().write(dir + "/small.ot"));
  const LoadedWorld world = loadWorld(ConfigNode::parse(
      "bounds: {min: [0, 0, 0], max: [5, 5, 5]}\noctomap: small.ot\n", dir + "/inline.yaml"));
  EXPECT_FALSE(world.obstacles->isFree(Vec3(1.05, 1.05, 1.05), kTiny));
  EXPECT_TRUE(world.obstacles->isFree(Vec3(1.25, 1.05, 1.05), kTiny));

  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(1, 1, 1), true);
  ASSERT_TRUE(color.write(dir + "/color.ot"));
  const std::string text = "bounds: {min: [0, 0, 0], max: [5, 5, 5]}\noctomap: color.ot\n";
  const std::string path = writeFile(dir + "/color.yaml", text);
  const std::string message = test::messageOf<ConfigError>([&] { loadWorldFile(path); });
  EXPECT_CONTAINS(message, "color.yaml:2:");
  EXPECT_CONTAINS(message, "octomap");
  EXPECT_CONTAINS(message, "ColorOcTree");
  EXPECT_CONTAINS(message, "expected an OcTree");
}

TEST(WorldLoader, PointCloudNanPointsAreSkipped) {
  const std::string dir = testDir("nan_cloud");
  writeFile(dir + "/c.pcd", pcdText({{"nan", "nan", "nan"},
                                     {"1.05", "1.05", "1.05"},
                                     {"nan", "2", "2"},
                                     {"2.05", "2.05", "2.05"},
                                     {"nan", "nan", "nan"}}));
  // Without its own resolution_m the cloud uses the world's.
  const LoadedWorld world = loadWorld(ConfigNode::parse(
      "bounds: {min: [0, 0, 0], max: [5, 5, 5]}\nresolution_m: 0.1\npoint_cloud: {file: c.pcd}\n",
      dir + "/w.yaml"));
  const FclWorld& w = *world.obstacles;
  EXPECT_EQ(w.obstacleCount(), 1u);
  EXPECT_FALSE(w.isFree(Vec3(1.05, 1.05, 1.05), kTiny));
  EXPECT_FALSE(w.isFree(Vec3(2.05, 2.05, 2.05), kTiny));
  EXPECT_TRUE(w.isFree(Vec3(1.15, 1.05, 1.05), kTiny));
  EXPECT_TRUE(w.isFree(Vec3(4.05, 2.05, 2.05), kTiny));
  EXPECT_EQ(w.obstaclesWithin(Vec3(1.5, 1.5, 1.5), 2.0).size(), 2u);
}

TEST(WorldLoader, EmptyWorldHasNoObstacles) {
  const LoadedWorld world =
      loadWorld(ConfigNode::parse("bounds: {min: [-1, -2, -3], max: [1, 2, 3]}\n", "w.yaml"));
  EXPECT_EQ(world.obstacles->obstacleCount(), 0u);
  EXPECT_DOUBLE_EQ(world.obstacles->resolution_m(), 0.1);
  EXPECT_EQ(world.bounds.min, Vec3(-1, -2, -3));
  EXPECT_EQ(world.source, "w.yaml");
}

TEST(WorldLoader, RobotBodies) {
  auto body = [](const std::string& text) { return loadRobotBody(ConfigNode::parse(text, "robot.yaml")); };
  EXPECT_EQ(body("{radius_m: 0.25}").shape, RobotBody::Shape::Sphere);
  EXPECT_DOUBLE_EQ(body("{radius_m: 0.25}").radius_m, 0.25);
  EXPECT_DOUBLE_EQ(body("{shape: sphere, radius_m: 0.4}").radius_m, 0.4);
  const RobotBody box = body("{shape: box, size_m: [0.8, 0.6, 0.3]}");
  EXPECT_EQ(box.shape, RobotBody::Shape::Box);
  EXPECT_EQ(box.size_m, Vec3(0.8, 0.6, 0.3));

  auto error = [&](const std::string& text) { return test::messageOf<ConfigError>([&] { body(text); }); };
  EXPECT_CONTAINS(error("{shape: box, radius_m: 0.3}"), "radius_m: unknown key; accepted: shape, size_m");
  EXPECT_CONTAINS(error("{shape: sphere, size_m: [1, 1, 1]}"), "size_m: unknown key");
  EXPECT_CONTAINS(error("{shape: cone, radius_m: 1}"), "shape: unknown value 'cone'; accepted: sphere, box");
  EXPECT_CONTAINS(error("{shape: sphere}"), "missing required key 'radius_m'");
  EXPECT_CONTAINS(error("{radius_m: 0}"), "radius_m: must be > 0");
  EXPECT_CONTAINS(error("{shape: box, size_m: [1, -1, 1]}"), "size_m[1]: must be > 0");
  EXPECT_CONTAINS(error("{shape: box, size_m: [1, 1]}"), "expected a list of 3 numbers");
}

TEST(ProblemLoader, ReadsEveryKeyAndResolvesTheWorldRelativeToTheProblem) {
  const std::string dir = testDir("problem");
  ASSERT_TRUE(fs::create_directories(dir + "/maps"));
  ASSERT_TRUE(smallTree().writeBinary(dir + "/maps/small.bt"));
  writeFile(dir + "/worlds/w.yaml",
            "bounds: {min: [0, 0, 0], max: [10, 10, 10]}\noctomap: ../maps/small.bt\n");
  const std::string path = writeFile(dir + "/problems/hop.yaml",
                                     "world: ../worlds/w.yaml\n"
                                     "robot: {shape: box, size_m: [0.4, 0.4, 0.2]}\n"
                                     "start: [0.5, 0.5, 0.5]\n"
                                     "goal: [9, 9, 9]\n"
                                     "planner: rrt_connect\n"
                                     "target_trajectory: [[0.5, 0.5, 0.5], [5, 5, 5], [9, 9, 9]]\n");
  const PlanningProblem p = loadProblem(path);
  EXPECT_EQ(p.name, "hop");
  EXPECT_EQ(p.source, path);
  EXPECT_EQ(p.world.source, fs::path(dir + "/worlds/w.yaml").lexically_normal().string());
  EXPECT_EQ(p.robot.shape, RobotBody::Shape::Box);
  EXPECT_EQ(p.start, Vec3(0.5, 0.5, 0.5));
  EXPECT_EQ(p.goal, Vec3(9, 9, 9));
  ASSERT_TRUE(p.planner.has_value());
  EXPECT_EQ(*p.planner, "rrt_connect");
  ASSERT_EQ(p.target_trajectory.size(), 3u);
  EXPECT_EQ(p.target_trajectory[1], Vec3(5, 5, 5));
  EXPECT_FALSE(p.world.obstacles->isFree(Vec3(1.1, 1.1, 1.1), kTiny));
}

TEST(ProblemLoader, InlineWorldAndDefaults) {
  const std::string path = writeFile(testDir("inline") + "/short.yaml",
                                     "world:\n"
                                     "  bounds: {min: [0, 0, 0], max: [4, 4, 4]}\n"
                                     "  obstacles: [{type: sphere, center: [2, 2, 2], radius: 1}]\n"
                                     "start: [0.5, 0.5, 0.5]\n"
                                     "goal: [3.5, 3.5, 3.5]\n");
  const PlanningProblem p = loadProblem(path);
  EXPECT_EQ(p.name, "short");
  EXPECT_EQ(p.world.source, path);
  EXPECT_EQ(p.robot.shape, RobotBody::Shape::Sphere);  // default robot: sphere of 0.3 m
  EXPECT_DOUBLE_EQ(p.robot.radius_m, 0.3);
  EXPECT_FALSE(p.planner.has_value());
  EXPECT_TRUE(p.target_trajectory.empty());
  EXPECT_FALSE(p.world.obstacles->isFree(Vec3(2, 2, 3.2), p.robot));
}

// ---- Errors: each names the file, the line and the key path.

struct ErrorCase {
  const char* what;
  std::string text;
  std::string line_needle;  // the line the error must point at
  std::vector<std::string> expected;
};

void expectError(const std::string& dir, const ErrorCase& c, std::size_t index, bool as_problem) {
  SCOPED_TRACE(c.what);
  const std::string name = std::string(as_problem ? "problem_" : "world_") + std::to_string(index) + ".yaml";
  const std::string path = writeFile(dir + "/" + name, c.text);
  const std::string message = test::messageOf<ConfigError>([&] {
    if (as_problem)
      loadProblem(path);
    else
      loadWorldFile(path);
  });
  EXPECT_CONTAINS(message, name + ":" + std::to_string(lineOf(c.text, c.line_needle)) + ":");
  for (const std::string& e : c.expected) EXPECT_CONTAINS(message, e);
}

void expectErrors(const std::string& dir, const std::vector<ErrorCase>& cases, bool as_problem = false) {
  for (std::size_t i = 0; i < cases.size(); ++i) expectError(dir, cases[i], i, as_problem);
}

const std::string kBounds = "bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n";

TEST(WorldLoaderErrors, ObstacleErrors) {
  const std::string dir = testDir("obstacle_errors");
  const std::vector<ErrorCase> cases = {
      {"unknown key in an obstacle",
       kBounds + "obstacles:\n  - {type: box, center: [1, 1, 1], size: [1, 1, 1]}\n"
                 "  - type: sphere\n    center: [5, 5, 5]\n    radius: 1\n    colour: red\n",
       "colour",
       {"obstacles[1].colour: unknown key; accepted: type, center, radius"}},
      {"wrong type",
       kBounds + "obstacles:\n  - type: sphere\n    center: [5, 5, 5]\n    radius: big\n",
       "radius",
       {"obstacles[0].radius", "expected a number, got 'big'"}},
      {"negative radius",
       kBounds + "obstacles:\n  - type: cylinder\n    center: [5, 5, 5]\n    radius: -0.5\n    height: 2\n",
       "radius",
       {"obstacles[0].radius", "must be > 0"}},
      {"zero box size",
       kBounds + "obstacles:\n  - {type: box, center: [1, 1, 1], size: [1, 0, 1]}\n",
       "size",
       {"obstacles[0].size[1]", "must be > 0"}},
      {"unknown obstacle type",
       kBounds + "obstacles:\n  - {type: box, center: [1, 1, 1], size: [1, 1, 1]}\n"
                 "  - {type: cone, center: [1, 1, 1]}\n",
       "cone",
       {"obstacles[1].type", "unknown value 'cone'; accepted: box, sphere, cylinder"}},
      {"misspelt type key",
       kBounds + "obstacles:\n  - {tpye: box, center: [1, 1, 1], size: [1, 1, 1]}\n",
       "tpye",
       {"obstacles[0].tpye: unknown key"}},
      {"missing type",
       kBounds + "obstacles:\n  - {center: [1, 1, 1], size: [1, 1, 1]}\n",
       "center",
       {"obstacles[0]", "missing required key 'type'"}},
      {"centre with two numbers",
       kBounds + "obstacles:\n  - {type: sphere, center: [1, 1], radius: 1}\n",
       "center",
       {"obstacles[0].center", "expected a list of 3 numbers"}},
      {"obstacles not a list",
       kBounds + "obstacles:\n  type: box\n",
       "type",
       {"obstacles", "expected a list"}},
  };
  expectErrors(dir, cases);
}

TEST(WorldLoaderErrors, BoundsAndTopLevelErrors) {
  const std::string dir = testDir("bounds_errors");
  const std::vector<ErrorCase> cases = {
      {"min not below max",
       "resolution_m: 0.1\nbounds: {min: [0, 0, 5], max: [10, 10, 5]}\n",
       "bounds",
       {"bounds", "min must be < max", "on z"}},
      {"min above max", "bounds:\n  min: [0, 11, 0]\n  max: [10, 10, 10]\n", "min:", {"bounds", "on y"}},
      {"unknown key in bounds",
       "bounds: {min: [0, 0, 0], max: [10, 10, 10], mid: [5, 5, 5]}\n",
       "bounds",
       {"bounds.mid: unknown key; accepted: min, max"}},
      {"missing bounds",
       "resolution_m: 0.1\nobstacles: []\n",
       "resolution_m",
       {"missing required key 'bounds'"}},
      {"unknown top-level key",
       kBounds + "obstacle:\n  - {type: box, center: [1, 1, 1], size: [1, 1, 1]}\n",
       "obstacle:",
       {"obstacle: unknown key; accepted: bounds, resolution_m, obstacles, octomap, point_cloud, "
        "voxel_collision"}},
      {"unknown voxel collision mode",
       kBounds + "voxel_collision: octree\n",
       "voxel_collision",
       {"voxel_collision: unknown value 'octree'; accepted: grid, fcl"}},
      {"negative resolution",
       kBounds + "resolution_m: -0.1\n",
       "resolution_m",
       {"resolution_m: must be > 0"}},
  };
  expectErrors(dir, cases);
}

TEST(WorldLoaderErrors, FileErrors) {
  const std::string dir = testDir("file_errors");
  writeFile(dir + "/corrupt.bt", "this is not an octree\n\x01\x02\x03");
  {
    // A real .bt cut in half.
    ASSERT_TRUE(smallTree().writeBinary(dir + "/whole.bt"));
    std::ifstream in(dir + "/whole.bt", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    writeFile(dir + "/truncated.bt", bytes.substr(0, bytes.find("data\n") + 5 + 3));
  }
  writeFile(dir + "/corrupt.ot", "# Octomap OcTree file\nid OcTree\nsize 99\nres 0.1\ndata\n\x07");
  writeFile(dir + "/map.txt", "hello\n");
  writeFile(dir + "/corrupt.pcd", "this is not a point cloud\n");
  writeFile(dir + "/short.pcd",
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
            "HEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n");
  writeFile(dir + "/no_xyz.pcd",
            "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\n"
            "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n");
  const std::vector<ErrorCase> cases = {
      {"missing octomap file",
       kBounds + "octomap: maps/nothere.bt\n",
       "octomap",
       {"octomap: file not found", "maps/nothere.bt"}},
      {"corrupt .bt",
       kBounds + "octomap: corrupt.bt\n",
       "octomap",
       {"octomap", "not an OctoMap file", "corrupt.bt"}},
      {"truncated .bt", kBounds + "octomap: truncated.bt\n", "octomap", {"octomap", "truncated.bt"}},
      {"corrupt .ot", kBounds + "octomap: corrupt.ot\n", "octomap", {"octomap", "corrupt.ot"}},
      {"unsupported octomap extension",
       kBounds + "octomap: map.txt\n",
       "octomap",
       {"octomap", "accepted extensions: .bt, .ot"}},
      {"missing pcd",
       kBounds + "point_cloud:\n  file: clouds/nothere.pcd\n",
       "file:",
       {"point_cloud.file: file not found", "clouds/nothere.pcd"}},
      {"corrupt pcd",
       kBounds + "point_cloud:\n  file: corrupt.pcd\n",
       "file:",
       {"point_cloud.file", "not a valid .pcd header", "corrupt.pcd"}},
      {"truncated pcd",
       kBounds + "point_cloud:\n  file: short.pcd\n",
       "file:",
       {"point_cloud.file", "truncated", "short.pcd"}},
      {"pcd without x, y, z",
       kBounds + "point_cloud:\n  file: no_xyz.pcd\n",
       "file:",
       {"point_cloud.file", "needs fields x, y and z"}},
      {"unknown key in point_cloud",
       kBounds + "point_cloud:\n  file: corrupt.pcd\n  voxel: 0.1\n",
       "voxel",
       {"point_cloud.voxel: unknown key; accepted: file, resolution_m"}},
  };
  expectErrors(dir, cases);
}

TEST(ProblemLoaderErrors, ProblemErrors) {
  const std::string dir = testDir("problem_errors");
  const std::string world = "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n";
  const std::vector<ErrorCase> cases = {
      {"unknown top-level key",
       world + "start: [1, 1, 1]\ngoal: [2, 2, 2]\ngoall: [3, 3, 3]\n",
       "goall",
       {"goall: unknown key; accepted: world, robot, start, goal, planner, target_trajectory"}},
      {"missing goal", world + "start: [1, 1, 1]\n", "world", {"missing required key 'goal'"}},
      {"start not a vector",
       world + "start: 1\ngoal: [2, 2, 2]\n",
       "start",
       {"start", "expected a list of 3"}},
      {"short trajectory",
       world + "start: [1, 1, 1]\ngoal: [2, 2, 2]\ntarget_trajectory: [[1, 1, 1]]\n",
       "target_trajectory",
       {"target_trajectory", "at least 2 points"}},
      {"inline world error keeps the world. prefix",
       world + "  obstacles:\n    - {type: sphere, center: [1, 1, 1], radius: -1}\nstart: [1, 1, 1]\ngoal: "
               "[2, 2, 2]\n",
       "radius",
       {"world.obstacles[0].radius", "must be > 0"}},
      {"robot with the other shape's key",
       world + "robot: {shape: box, radius_m: 0.3}\nstart: [1, 1, 1]\ngoal: [2, 2, 2]\n",
       "robot",
       {"robot.radius_m: unknown key"}},
      {"missing world file",
       "world: ../nowhere/w.yaml\nstart: [1, 1, 1]\ngoal: [2, 2, 2]\n",
       "world",
       {"world: file not found", "nowhere/w.yaml"}},
  };
  expectErrors(dir, cases, /*as_problem=*/true);
}

TEST(ProblemLoaderErrors, ErrorsInsideAReferencedWorldFileNameThatFile) {
  const std::string dir = testDir("nested_errors");
  const std::string world_text = kBounds + "obstacles:\n  - {type: sphere, center: [1, 1, 1], radius: -2}\n";
  writeFile(dir + "/worlds/bad_world.yaml", world_text);
  const std::string path =
      writeFile(dir + "/p.yaml", "world: worlds/bad_world.yaml\nstart: [1, 1, 1]\ngoal: [2, 2, 2]\n");
  const std::string message = test::messageOf<ConfigError>([&] { loadProblem(path); });
  EXPECT_CONTAINS(message, "bad_world.yaml:" + std::to_string(lineOf(world_text, "radius")) + ":");
  EXPECT_CONTAINS(message, "obstacles[0].radius");
}

// ---- The shipped example problems.

// Breadth-first search on a lattice anchored at the start, edges checked with the swept-volume
// test for the robot grown by `margin`: a deterministic proof that a path with at least that
// clearance exists (not a planner).
Path3 latticePath(const PlanningProblem& p, double step, double margin) {
  const FclWorld& w = *p.world.obstacles;
  RobotBody grown = p.robot;
  grown.radius_m += margin;
  grown.size_m.array() += 2 * margin;
  using Key = std::array<int, 3>;
  auto at = [&](const Key& k) { return Vec3(p.start + step * Vec3(k[0], k[1], k[2])); };
  std::map<Key, Key> parent;
  std::deque<Key> open{{0, 0, 0}};
  parent[{0, 0, 0}] = {0, 0, 0};
  const int dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!open.empty()) {
    const Key k = open.front();
    open.pop_front();
    if ((at(k) - p.goal).norm() < 2 * step && w.isSegmentFree(at(k), p.goal, grown)) {
      Path3 path{p.goal};
      for (Key c = k;; c = parent[c]) {
        path.push_back(at(c));
        if (c == Key{0, 0, 0}) break;
      }
      return Path3(path.rbegin(), path.rend());
    }
    for (const auto& d : dirs) {
      const Key n{k[0] + d[0], k[1] + d[1], k[2] + d[2]};
      if (parent.count(n) || !p.world.bounds.contains(at(n))) continue;
      if (!w.isSegmentFree(at(k), at(n), grown)) continue;
      parent[n] = k;
      open.push_back(n);
    }
  }
  return {};
}

TEST(ExampleProblems, AreSolvableAndNotTrivial) {
  const std::vector<std::string> names = {"boxes", "forest", "octomap", "point_cloud", "wall_box_robot"};
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const std::string path = test::sourceConfig("problems/" + name + ".yaml");
    const PlanningProblem p = loadProblem(path);
    EXPECT_EQ(p.name, name);
    const FclWorld& w = *p.world.obstacles;
    ASSERT_TRUE(p.world.bounds.contains(p.start));
    ASSERT_TRUE(p.world.bounds.contains(p.goal));
    EXPECT_TRUE(w.isFree(p.start, p.robot));
    EXPECT_TRUE(w.isFree(p.goal, p.robot));
    EXPECT_FALSE(w.isSegmentFree(p.start, p.goal, p.robot)) << "the straight line should be blocked";

    // With 1 cm to spare, so the oracle's verdict is not a tie on exact contact.
    const Path3 route = latticePath(p, 0.4, 0.01);
    ASSERT_FALSE(route.empty()) << "no path on a 0.4 m lattice";
    // The independent oracle reads the same files and agrees at 1 mm spacing.
    test::AnalyticWorld truth = test::AnalyticWorld::fromProblemFile(path);
    EXPECT_FALSE(truth.empty());
    const auto check = truth.checkPath(route, p.robot);
    EXPECT_TRUE(check.free) << check.describe();
    EXPECT_GT(check.min_clearance, 0.0099);
    EXPECT_FALSE(truth.checkPath({p.start, p.goal}, p.robot).free);
  }
}

TEST(ExampleProblems, BoxesWorldFileLoadsOnItsOwn) {
  const LoadedWorld world = loadWorldFile(test::sourceConfig("worlds/boxes.yaml"));
  EXPECT_EQ(world.obstacles->obstacleCount(), 5u);
  EXPECT_DOUBLE_EQ(world.obstacles->resolution_m(), 0.1);
  EXPECT_EQ(world.bounds.max, Vec3(10, 10, 10));
}

TEST(WorldLoader, VoxelCollisionModeIsRead) {
  const std::string bounds = "bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n";
  const auto grid = loadWorldFile(test::writeTestFile("voxel_mode_default.yaml", bounds));
  EXPECT_EQ(grid.obstacles->voxelCollision(), VoxelCollision::Grid);
  const auto fcl =
      loadWorldFile(test::writeTestFile("voxel_mode_fcl.yaml", bounds + "voxel_collision: fcl\n"));
  EXPECT_EQ(fcl.obstacles->voxelCollision(), VoxelCollision::Fcl);
}

}  // namespace
}  // namespace mavplan
