#include <mavplan/input_file.hpp>
#include <mavplan/limits.hpp>
#include <mavplan/world_loader.hpp>

#include <mavplan/shapes.hpp>

#include "octree_file.hpp"
#include "pcd_loader.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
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
  if (const std::string why = inputFileProblem(path, kMaxDataFileBytes); !why.empty())
    node.fail(why == "file not found" ? "file not found: " + path : path + " " + why);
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
  if (!(box.min.cwiseAbs().maxCoeff() <= kMaxCoordinate_m &&
        box.max.cwiseAbs().maxCoeff() <= kMaxCoordinate_m))
    node.fail("bounds must lie within ±100 km on every axis (limits.hpp)");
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
  try {
    return detail::readOctreeFile(path);  // checked before liboctomap parses it (octree_file.hpp)
  } catch (const std::runtime_error& e) {
    node.fail(e.what());
  }
}

// Whether any occupied leaf of `tree` overlaps `bounds`.
bool occupiesBounds(const octomap::OcTree& tree, const Aabb& bounds) {
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const Vec3 c(it.getX(), it.getY(), it.getZ());
    if (((c.array() + h) >= bounds.min.array()).all() && ((c.array() - h) <= bounds.max.array()).all())
      return true;
  }
  return false;
}

void addPointCloud(FclWorld& world, const ConfigNode& node, double default_resolution, const Aabb& bounds) {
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
  std::size_t skipped = 0;
  try {
    // Non-finite points (PCL's NaN placeholders in organised clouds) are skipped.
    skipped = world.addVoxels(points, voxel, "point cloud " + fs::path(path).filename().string());
  } catch (const std::exception& e) {
    file.fail(path + ": " + e.what());
  }
  // A damaged cloud must never become free space.
  if (skipped == points.size())
    file.fail("point cloud " + path + " has no finite point (" + std::to_string(points.size()) +
              " points): an empty map is refused, it would let a planner through anything");
  if (std::none_of(points.begin(), points.end(),
                   [&](const Vec3& p) { return p.allFinite() && bounds.contains(p); }))
    file.fail("point cloud " + path + ": none of its " + std::to_string(points.size() - skipped) +
              " points lies inside the world bounds (a damaged file, or the wrong frame or units?)");
}

LoadedWorld loadWorldMap(const ConfigNode& node) {
  if (!node.isMap())
    node.fail("expected a world file path or a map with bounds, obstacles, octomap, point_cloud");
  node.allowOnly({"bounds", "resolution_m", "obstacles", "octomap", "point_cloud", "voxel_collision"});
  LoadedWorld out;
  out.source = node.file();
  out.bounds = loadBounds(node.required("bounds"));
  // The planning lattice: resolution_m, else an OctoMap's own voxel size (a 1 m map planned on
  // the 0.1 m default costs 1,000x the nodes for nothing), else 0.1 m.
  std::shared_ptr<const octomap::OcTree> tree;
  const auto octomap = node.optional("octomap");
  if (octomap) tree = readOctree(*octomap);
  const auto resolution_node = node.optional("resolution_m");
  const double resolution = resolution_node ? resolution_node->asPositive()
                            : tree          ? tree->getResolution()
                                            : kDefaultResolution;
  out.obstacles = std::make_shared<FclWorld>(resolution);
  // grid (default): voxels checked on dilated bitmaps; fcl: FCL's OcTree, the reference.
  if (const auto mode = node.optional("voxel_collision"))
    out.obstacles->setVoxelCollision(mode->asChoice({"grid", "fcl"}) == "fcl" ? VoxelCollision::Fcl
                                                                              : VoxelCollision::Grid);
  if (auto obstacles = node.optional("obstacles"))
    for (const auto& o : obstacles->elements()) addObstacle(*out.obstacles, o);
  if (tree) {
    if (!occupiesBounds(*tree, out.bounds))
      octomap->fail(
          "OctoMap file " + existingFile(*octomap) +
          ": none of its occupied voxels lies inside the world bounds (a damaged file, or the wrong "
          "frame or units?)");
    out.obstacles->addOctree(tree, "octomap " + fs::path(octomap->asString()).filename().string());
  }
  if (auto cloud = node.optional("point_cloud"))
    addPointCloud(*out.obstacles, *cloud, resolution, out.bounds);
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
