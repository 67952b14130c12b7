#include <mavplan/world_loader.hpp>

#include <mavplan/shapes.hpp>

#include "octomap_quiet.hpp"
#include "pcd_loader.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mavplan {

namespace fs = std::filesystem;

namespace {

constexpr double kDefaultResolution = 0.1;
constexpr double kDefaultRobotRadius = 0.3;

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// A file named by `node`, resolved against the YAML file it is written in.
std::string existingFile(const ConfigNode& node) {
  const std::string path = node.resolvePath(node.asString());
  std::error_code ec;
  if (!fs::exists(path, ec)) node.fail("file not found: " + path);
  if (fs::is_directory(path, ec)) node.fail("is a directory, expected a file: " + path);
  return path;
}

// "box obstacles[2] (boxes.yaml:12)": shows up when a start or goal is occupied.
std::string obstacleName(const ConfigNode& node, const std::string& type) {
  std::string name = type + " " + node.keyPath() + " (" + fs::path(node.file()).filename().string();
  if (node.yaml().Mark().line >= 0) name += ":" + std::to_string(node.yaml().Mark().line + 1);
  return name + ")";
}

Aabb loadBounds(const ConfigNode& node) {
  node.allowOnly({"min", "max"});
  Aabb box;
  box.min = node.required("min").asVec3();
  box.max = node.required("max").asVec3();
  static const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!(box.min[i] < box.max[i]))
      node.fail(std::string("min must be < max on every axis; on ") + axes[i] + ": min " +
                number(box.min[i]) + ", max " + number(box.max[i]));
  }
  return box;
}

void addObstacle(FclWorld& world, const ConfigNode& node) {
  const Shape shape = readShape(node);
  world.addShape(shape, obstacleName(node, toString(shape.type)));
}

std::shared_ptr<const octomap::OcTree> readOctree(const ConfigNode& node) {
  const std::string path = existingFile(node);
  const std::string ext = fs::path(path).extension().string();
  if (ext != ".bt" && ext != ".ot")
    node.fail("unsupported OctoMap file '" + path + "'; accepted extensions: .bt, .ot");
  // Read from a stream we own: OctoMap accepts a truncated file (it stops at end of file and
  // reports success), but the stream's fail bit shows that it ran out of data.
  std::ifstream in(path, std::ios::binary);
  if (!in) node.fail("cannot open OctoMap file " + path);
  const QuietOctomap quiet;
  if (ext == ".bt") {
    auto tree = std::make_shared<octomap::OcTree>(kDefaultResolution);  // the file sets the resolution
    if (!tree->readBinary(in) || in.fail())
      node.fail("cannot read OctoMap binary file " + path + " (corrupt, truncated or not a .bt)");
    return tree;
  }
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(in));
  if (!tree || in.fail())
    node.fail("cannot read OctoMap file " + path + " (corrupt, truncated or not a .ot)");
  if (auto* occupancy = dynamic_cast<octomap::OcTree*>(tree.get())) {
    tree.release();
    return std::shared_ptr<const octomap::OcTree>(occupancy);
  }
  node.fail("OctoMap file " + path + " holds a " + tree->getTreeType() + ", expected an OcTree");
}

void addPointCloud(FclWorld& world, const ConfigNode& node, double default_resolution) {
  node.allowOnly({"file", "resolution_m"});
  const ConfigNode file = node.required("file");
  const std::string path = existingFile(file);
  const auto resolution = node.optional("resolution_m");
  const double voxel = resolution ? resolution->asPositive() : default_resolution;
  std::vector<Vec3> points;
  try {
    points = detail::loadPcdPoints(path);
  } catch (const std::exception& e) {
    file.fail(e.what());
  }
  try {
    // Non-finite points (PCL's NaN placeholders in organised clouds) are skipped.
    world.addVoxels(points, voxel, "point cloud " + fs::path(path).filename().string());
  } catch (const std::exception& e) {
    file.fail(e.what());
  }
}

LoadedWorld loadWorldMap(const ConfigNode& node) {
  if (!node.isMap())
    node.fail("expected a world file path or a map with bounds, obstacles, octomap, point_cloud");
  node.allowOnly({"bounds", "resolution_m", "obstacles", "octomap", "point_cloud"});
  LoadedWorld out;
  out.source = node.file();
  out.bounds = loadBounds(node.required("bounds"));
  const auto resolution_node = node.optional("resolution_m");
  const double resolution = resolution_node ? resolution_node->asPositive() : kDefaultResolution;
  out.obstacles = std::make_shared<FclWorld>(resolution);
  if (auto obstacles = node.optional("obstacles"))
    for (const auto& o : obstacles->elements()) addObstacle(*out.obstacles, o);
  if (auto octomap = node.optional("octomap")) {
    const std::string name = "octomap " + fs::path(octomap->asString()).filename().string();
    out.obstacles->addOctree(readOctree(*octomap), name);
  }
  if (auto cloud = node.optional("point_cloud")) addPointCloud(*out.obstacles, *cloud, resolution);
  return out;
}

}  // namespace

LoadedWorld loadWorld(const ConfigNode& node) {
  if (node.isScalar()) return loadWorldFile(existingFile(node));
  return loadWorldMap(node);
}

LoadedWorld loadWorldFile(const std::string& path) { return loadWorldMap(ConfigNode::loadFile(path)); }

RobotBody loadRobotBody(const ConfigNode& node) {
  if (!node.isMap()) node.fail("expected a map such as {shape: sphere, radius_m: 0.3}");
  const auto shape = node.optional("shape");
  const std::string kind = shape ? shape->asChoice({"sphere", "box"}) : "sphere";
  if (kind == "sphere") {
    node.allowOnly({"shape", "radius_m"});
    return RobotBody::sphere(node.required("radius_m").asPositive());
  }
  node.allowOnly({"shape", "size_m"});
  return RobotBody::box(node.required("size_m").asPositiveVec3());
}

PlanningProblem loadProblem(const std::string& path) { return loadProblem(ConfigNode::loadFile(path)); }

PlanningProblem loadProblem(const ConfigNode& node) {
  if (!node.isMap()) node.fail("expected a map with world, start and goal");
  node.allowOnly({"world", "robot", "start", "goal", "planner", "target_trajectory"});
  PlanningProblem p;
  p.source = node.file();
  p.name = fs::path(node.file()).stem().string();
  p.world = loadWorld(node.required("world"));
  // Without `robot`, a sphere of 0.3 m (a typical small multirotor with propeller guards).
  p.robot = RobotBody::sphere(kDefaultRobotRadius);
  if (auto robot = node.optional("robot")) p.robot = loadRobotBody(*robot);
  p.start = node.required("start").asVec3();
  p.goal = node.required("goal").asVec3();
  if (auto planner = node.optional("planner")) p.planner = planner->asString();
  if (auto trajectory = node.optional("target_trajectory")) {
    p.target_trajectory = trajectory->asVec3List();
    if (p.target_trajectory.size() < 2)
      trajectory->fail("needs at least 2 points, got " + std::to_string(p.target_trajectory.size()));
  }
  return p;
}

}  // namespace mavplan
