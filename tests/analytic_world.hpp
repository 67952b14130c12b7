#pragma once
// An independent oracle for collision results: boxes, spheres and vertical cylinders answered
// with exact closed-form signed distances in plain math (no FCL), so tests can check FclWorld
// and planned paths against something that shares none of its code.
//
// AnalyticWorld::fromProblemFile / fromWorldFile read the same YAML worlds as the loader, but
// with yaml-cpp directly (an OctoMap becomes one box per occupied leaf, an ASCII .pcd one box
// per voxel), so a loader bug cannot hide in both.
//
// Typical use in a planning test:
//   auto truth = mavplan::test::AnalyticWorld::fromProblemFile(problem_path);
//   auto check = truth.checkPath(result.waypoints, problem.robot);   // every 1 mm
//   EXPECT_TRUE(check.free) << check.describe();
#include <mavplan/geometry.hpp>

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace mavplan::test {

class AnalyticWorld {
 public:
  struct Box {
    Vec3 center, half;
  };
  struct Sphere {
    Vec3 center;
    double radius;
  };
  struct Cylinder {  // vertical: axis along z
    Vec3 center;
    double radius, half_height;
  };

  Aabb bounds;  // filled by the YAML readers; informational otherwise

  void addBox(const Vec3& center, const Vec3& size) { boxes_.push_back({center, 0.5 * size}); }
  void addSphere(const Vec3& center, double radius) { spheres_.push_back({center, radius}); }
  void addCylinder(const Vec3& center, double radius, double height) {
    cylinders_.push_back({center, radius, 0.5 * height});
  }
  std::size_t size() const { return boxes_.size() + spheres_.size() + cylinders_.size(); }
  bool empty() const { return size() == 0; }

  // ---- Exact signed distances. Positive: the exact gap. Zero: touching. Negative: the
  // interiors overlap (the magnitude is a penetration estimate, exact for box-box).

  // Point to solid obstacles (the distance of the closest obstacle point; negative inside).
  double pointDistance(const Vec3& p) const { return clearance(p, RobotBody::sphere(0.0)); }

  double clearance(const Vec3& p, const RobotBody& body) const {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < boxes_.size(); ++i)
      best = std::min(best, distanceTo({Kind::Box, i}, p, body));
    for (std::size_t i = 0; i < spheres_.size(); ++i)
      best = std::min(best, distanceTo({Kind::Sphere, i}, p, body));
    for (std::size_t i = 0; i < cylinders_.size(); ++i)
      best = std::min(best, distanceTo({Kind::Cylinder, i}, p, body));
    return best;
  }

  bool collides(const Vec3& p, const RobotBody& body) const { return clearance(p, body) <= 0.0; }

  // The closest obstacle point to `p` (p itself when inside, and when the world is empty).
  Vec3 nearestPoint(const Vec3& p) const {
    Vec3 best_point = p;
    double best = std::numeric_limits<double>::infinity();
    auto consider = [&](const Vec3& q) {
      const double d = (q - p).norm();
      if (d < best) best = d, best_point = q;
    };
    for (const Box& b : boxes_) consider(p.cwiseMax(b.center - b.half).cwiseMin(b.center + b.half));
    for (const Sphere& s : spheres_) {
      const Vec3 d = p - s.center;
      consider(d.norm() <= s.radius ? p : Vec3(s.center + d * (s.radius / d.norm())));
    }
    for (const Cylinder& c : cylinders_) {
      Vec3 q = p;
      const Eigen::Vector2d r = p.head<2>() - c.center.head<2>();
      if (r.norm() > c.radius) q.head<2>() = c.center.head<2>() + r * (c.radius / r.norm());
      q.z() = std::clamp(p.z(), c.center.z() - c.half_height, c.center.z() + c.half_height);
      consider(q);
    }
    return best_point;
  }

  // ---- Path checking by dense sampling.

  struct PathCheck {
    bool free = true;       // every sample has clearance > tolerance, every waypoint in bounds
    bool in_bounds = true;  // only meaningful when `bounds` was set (min < max)
    double min_clearance = std::numeric_limits<double>::infinity();  // exact when < cull margin
    Vec3 worst = Vec3::Zero();
    std::size_t worst_segment = 0;
    std::size_t samples = 0;
    std::string describe() const {
      std::ostringstream out;
      out << (free ? "free" : "NOT free") << (in_bounds ? "" : " (leaves bounds)") << ", min clearance "
          << min_clearance << " m at (" << worst.transpose() << ") on segment " << worst_segment << ", "
          << samples << " samples";
      return out.str();
    }
  };

  // Samples every segment at <= step_m spacing (both ends included). Since clearance is
  // 1-Lipschitz in position, the true minimum is within step_m / 2 of the sampled one.
  PathCheck checkPath(const Path3& path, const RobotBody& body, double step_m = 1e-3,
                      double tolerance_m = 0.0) const {
    PathCheck out;
    const bool have_bounds = (bounds.min.array() < bounds.max.array()).all();
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (have_bounds && !((path[i].array() >= bounds.min.array() - 1e-9).all() &&
                           (path[i].array() <= bounds.max.array() + 1e-9).all()))
        out.in_bounds = false;
      const Vec3 a = path[i];
      const Vec3 b = i + 1 < path.size() ? path[i + 1] : path[i];
      if (i + 1 == path.size() && i > 0) break;  // a lone last point was the previous segment's end
      const std::size_t n = std::max<std::size_t>(1, std::ceil((b - a).norm() / step_m));
      // Obstacles farther than `margin` from the whole segment cannot be the closest one when
      // the closest is nearer than `margin`; skipping them keeps big voxel worlds quick.
      const double margin = body.boundingRadius() + 1.0;
      const std::vector<Ref> near =
          candidates(a.cwiseMin(b).array() - margin, a.cwiseMax(b).array() + margin);
      for (std::size_t k = 0; k <= n; ++k) {
        const Vec3 p = a + (b - a) * (static_cast<double>(k) / n);
        double c = std::numeric_limits<double>::infinity();
        for (const Ref& r : near) c = std::min(c, distanceTo(r, p, body));
        ++out.samples;
        if (c < out.min_clearance) out.min_clearance = c, out.worst = p, out.worst_segment = i;
      }
    }
    out.free = out.in_bounds && out.min_clearance > tolerance_m;
    return out;
  }

  // Minimum clearance along the straight segment a -> b, sampled at `step_m`.
  double segmentClearance(const Vec3& a, const Vec3& b, const RobotBody& body, double step_m = 1e-3) const {
    return checkPath({a, b}, body, step_m).min_clearance;
  }

  // ---- Reading the YAML world formats (independently of mavplan's loader).

  static AnalyticWorld fromWorldFile(const std::string& path) {
    return fromWorldNode(YAML::LoadFile(path), std::filesystem::path(path).parent_path());
  }

  // `world:` is either a path (relative to the problem file) or an inline map.
  static AnalyticWorld fromProblemFile(const std::string& path) {
    const YAML::Node root = YAML::LoadFile(path);
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    const YAML::Node world = root["world"];
    if (world.IsScalar()) return fromWorldFile((dir / world.as<std::string>()).string());
    return fromWorldNode(world, dir);
  }

  static AnalyticWorld fromWorldNode(const YAML::Node& node, const std::filesystem::path& dir) {
    AnalyticWorld w;
    w.bounds.min = vec3(node["bounds"]["min"]);
    w.bounds.max = vec3(node["bounds"]["max"]);
    const double resolution = node["resolution_m"] ? node["resolution_m"].as<double>() : 0.1;
    for (const YAML::Node& o : node["obstacles"]) {
      const std::string type = o["type"].as<std::string>();
      if (type == "box")
        w.addBox(vec3(o["center"]), vec3(o["size"]));
      else if (type == "sphere")
        w.addSphere(vec3(o["center"]), o["radius"].as<double>());
      else if (type == "cylinder")
        w.addCylinder(vec3(o["center"]), o["radius"].as<double>(), o["height"].as<double>());
      else
        throw std::runtime_error("AnalyticWorld: unknown obstacle type " + type);
    }
    if (node["octomap"]) w.addOctomapFile((dir / node["octomap"].as<std::string>()).string());
    if (const YAML::Node pc = node["point_cloud"]) {
      const double voxel = pc["resolution_m"] ? pc["resolution_m"].as<double>() : resolution;
      w.addVoxelCloud(readAsciiPcd((dir / pc["file"].as<std::string>()).string()), voxel);
    }
    return w;
  }

  // Occupied leaves of an OctoMap, each as a box (a pruned leaf is one bigger box: same union).
  void addOctree(const octomap::OcTree& tree) {
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const octomap::OcTreeKey key = it.getKey();
      const unsigned depth = it.getDepth();
      // Double-precision centres (getCoordinate() is float).
      addBox(Vec3(tree.keyToCoord(key[0], depth), tree.keyToCoord(key[1], depth),
                  tree.keyToCoord(key[2], depth)),
             Vec3::Constant(it.getSize()));
    }
  }

  void addOctomapFile(const std::string& path) {
    if (path.size() > 3 && path.substr(path.size() - 3) == ".bt") {
      octomap::OcTree tree(0.1);
      if (!tree.readBinary(path)) throw std::runtime_error("AnalyticWorld: cannot read " + path);
      addOctree(tree);
      return;
    }
    std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(path));
    auto* occupancy = dynamic_cast<octomap::OcTree*>(tree.get());
    if (!occupancy) throw std::runtime_error("AnalyticWorld: not an OcTree: " + path);
    addOctree(*occupancy);
  }

  // One voxel box per distinct grid cell, on OctoMap's grid: cell k spans [k*res, (k+1)*res).
  void addVoxelCloud(const std::vector<Vec3>& points, double voxel) {
    std::set<std::tuple<long, long, long>> cells;
    const double inverse = 1.0 / voxel;  // multiply, as OctoMap does, to agree on cell borders
    for (const Vec3& p : points) {
      if (!p.allFinite()) continue;
      cells.emplace(std::floor(p.x() * inverse), std::floor(p.y() * inverse), std::floor(p.z() * inverse));
    }
    for (const auto& [i, j, k] : cells)
      addBox(Vec3(i + 0.5, j + 0.5, k + 0.5) * voxel, Vec3::Constant(voxel));
  }

  // x, y, z of an ASCII .pcd (the format of the example files); NaN points included.
  static std::vector<Vec3> readAsciiPcd(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("AnalyticWorld: cannot open " + path);
    std::vector<std::string> fields;
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream words(line);
      std::string key;
      words >> key;
      if (key == "FIELDS")
        for (std::string f; words >> f;) fields.push_back(f);
      if (key == "DATA") {
        std::string kind;
        words >> kind;
        if (kind != "ascii") throw std::runtime_error("AnalyticWorld: only ASCII .pcd is supported: " + path);
        break;
      }
    }
    auto index = [&](const std::string& name) {
      const auto it = std::find(fields.begin(), fields.end(), name);
      if (it == fields.end()) throw std::runtime_error("AnalyticWorld: no field " + name + " in " + path);
      return static_cast<std::size_t>(it - fields.begin());
    };
    const std::size_t ix = index("x"), iy = index("y"), iz = index("z");
    std::vector<Vec3> points;
    while (std::getline(in, line)) {
      std::istringstream words(line);
      std::vector<double> values;
      for (std::string w; words >> w;) values.push_back(std::strtod(w.c_str(), nullptr));  // "nan" -> NaN
      if (values.size() == fields.size()) points.emplace_back(values[ix], values[iy], values[iz]);
    }
    return points;
  }

  // ---- Closed-form signed distances (public so tests can spot-check the oracle itself).

  // Point to an axis-aligned box: exact outside, minus the distance to the nearest face inside.
  static double pointBox(const Vec3& p, const Vec3& center, const Vec3& half) {
    const Vec3 q = (p - center).cwiseAbs() - half;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }

  static double pointRect(const Eigen::Vector2d& p, const Eigen::Vector2d& center,
                          const Eigen::Vector2d& half) {
    const Eigen::Vector2d q = (p - center).cwiseAbs() - half;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }

  // Two signed distances along orthogonal subspaces combined into one, as for a product of
  // sets (a vertical cylinder is disk x interval; so is its gap to a box).
  static double combine(double dxy, double dz) {
    return std::hypot(std::max(dxy, 0.0), std::max(dz, 0.0)) + std::min(std::max(dxy, dz), 0.0);
  }

 private:
  enum class Kind { Box, Sphere, Cylinder };
  struct Ref {
    Kind kind;
    std::size_t index;
  };

  double distanceTo(const Ref& r, const Vec3& p, const RobotBody& body) const {
    const bool sphere_body = body.shape == RobotBody::Shape::Sphere;
    const Vec3 hb = 0.5 * body.size_m;
    switch (r.kind) {
      case Kind::Box: {
        const Box& b = boxes_[r.index];
        // Sphere body: point-to-box minus radius. Box body: point to the Minkowski sum.
        return sphere_body ? pointBox(p, b.center, b.half) - body.radius_m
                           : pointBox(p, b.center, b.half + hb);
      }
      case Kind::Sphere: {
        const Sphere& s = spheres_[r.index];
        return sphere_body ? (p - s.center).norm() - s.radius - body.radius_m
                           : pointBox(s.center, p, hb) - s.radius;
      }
      case Kind::Cylinder: {
        const Cylinder& c = cylinders_[r.index];
        const double dz = std::abs(p.z() - c.center.z()) - c.half_height - (sphere_body ? 0.0 : hb.z());
        if (sphere_body)
          return combine((p.head<2>() - c.center.head<2>()).norm() - c.radius, dz) - body.radius_m;
        return combine(pointRect(c.center.head<2>(), p.head<2>(), hb.head<2>()) - c.radius, dz);
      }
    }
    return std::numeric_limits<double>::infinity();
  }

  // Obstacles whose bounding box meets [lo, hi].
  std::vector<Ref> candidates(const Vec3& lo, const Vec3& hi) const {
    std::vector<Ref> out;
    auto meets = [&](const Vec3& c, const Vec3& h) {
      return ((c - h).array() <= hi.array()).all() && ((c + h).array() >= lo.array()).all();
    };
    for (std::size_t i = 0; i < boxes_.size(); ++i)
      if (meets(boxes_[i].center, boxes_[i].half)) out.push_back({Kind::Box, i});
    for (std::size_t i = 0; i < spheres_.size(); ++i)
      if (meets(spheres_[i].center, Vec3::Constant(spheres_[i].radius))) out.push_back({Kind::Sphere, i});
    for (std::size_t i = 0; i < cylinders_.size(); ++i) {
      const Cylinder& c = cylinders_[i];
      if (meets(c.center, Vec3(c.radius, c.radius, c.half_height))) out.push_back({Kind::Cylinder, i});
    }
    return out;
  }

  static Vec3 vec3(const YAML::Node& n) {
    return Vec3(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
  }

  std::vector<Box> boxes_;
  std::vector<Sphere> spheres_;
  std::vector<Cylinder> cylinders_;
};

}  // namespace mavplan::test
