#pragma once
// Basic geometric types shared by every plugin kind. World frame: ENU, metres.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace mavplan {

using Vec3 = Eigen::Vector3d;

struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// Position plus full attitude (the lidar needs roll and pitch; the planner only position and yaw).
struct Pose {
  Vec3 position = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// The vehicle's collision body: a sphere, or a box whose axes stay aligned with the world
// (a multirotor's yaw does not change which voxels it can reach enough to matter at planning
// resolution; an axis-aligned box keeps every check exact and cheap).
struct RobotBody {
  enum class Shape { Sphere, Box };
  Shape shape = Shape::Sphere;
  double radius_m = 0.3;              // Sphere
  Vec3 size_m = Vec3::Constant(0.6);  // Box: full edge lengths
  static RobotBody sphere(double radius_m) {
    RobotBody b;
    b.shape = Shape::Sphere;
    b.radius_m = radius_m;
    return b;
  }
  static RobotBody box(const Vec3& size_m) {
    RobotBody b;
    b.shape = Shape::Box;
    b.size_m = size_m;
    return b;
  }
  // Radius of the smallest sphere that contains the body.
  double boundingRadius() const { return shape == Shape::Sphere ? radius_m : 0.5 * size_m.norm(); }
};

// The horizontal part of v (z = 0), and its length.
inline Vec3 horizontal(const Vec3& v) { return Vec3(v.x(), v.y(), 0.0); }
inline double horizontalNorm(const Vec3& v) { return std::hypot(v.x(), v.y()); }

// `body` grown by margin_m on every side (the safety margin of conflict checks and replans).
RobotBody inflated(const RobotBody& body, double margin_m);

using Path3 = std::vector<Vec3>;

double pathLength(const Path3& path);

// Resamples a polyline at `count` points equally spaced in arc length (ends kept).
Path3 resampleByArcLength(const Path3& path, std::size_t count);

// Closest point to `p` on the polyline `path`.
Vec3 closestPointOnPath(const Path3& path, const Vec3& p);

}  // namespace mavplan
