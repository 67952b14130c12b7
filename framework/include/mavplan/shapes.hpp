#pragma once
// The obstacle primitives every world description shares: problem worlds (world_loader.hpp,
// checked with FCL), the simulator's world (plugins/drone_sim) and the flight sketch
// (simulation_truth.hpp). One type, one YAML reader, one signed distance.
//
//   {type: box, center: [x, y, z], size: [sx, sy, sz]}
//   {type: sphere, center: [x, y, z], radius: r}
//   {type: cylinder, center: [x, y, z], radius: r, height: h}   # vertical, centred mid-height
#include <mavplan/geometry.hpp>

namespace mavplan {

class ConfigNode;

// A primitive. `center` is the geometric centre (a cylinder is vertical, centred mid-height).
struct Shape {
  enum class Type { Box, Sphere, Cylinder };
  Type type = Type::Box;
  Vec3 center = Vec3::Zero();
  Vec3 size_m = Vec3::Zero();  // Box: full edge lengths
  double radius_m = 0.0;       // Sphere, Cylinder
  double height_m = 0.0;       // Cylinder
  Shape movedTo(const Vec3& c) const {
    Shape s = *this;
    s.center = c;
    return s;
  }
};
const char* toString(Shape::Type type);  // "box", "sphere", "cylinder"

// Signed distance from `p` to the surface of `shape`: negative inside. Exact for all three.
double signedDistance(const Shape& shape, const Vec3& p);

// Reads one shape. Without `center` when with_center is false (a moving obstacle's centre comes
// from its motion). ConfigError with file:line and key for an unknown type or key, a missing
// key, or a size that is not > 0.
Shape readShape(const ConfigNode& node, bool with_center = true);

}  // namespace mavplan
