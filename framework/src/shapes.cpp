#include <mavplan/config.hpp>
#include <mavplan/shapes.hpp>

#include <mavplan/limits.hpp>

#include <algorithm>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace mavplan {

const char* toString(Shape::Type type) {
  switch (type) {
    case Shape::Type::Box:
      return "box";
    case Shape::Type::Sphere:
      return "sphere";
    case Shape::Type::Cylinder:
      return "cylinder";
  }
  return "?";
}

double signedDistance(const Shape& shape, const Vec3& p) {
  const Vec3 d = p - shape.center;
  switch (shape.type) {
    case Shape::Type::Sphere:
      return d.norm() - shape.radius_m;
    case Shape::Type::Box: {
      const Vec3 q = d.cwiseAbs() - 0.5 * shape.size_m;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case Shape::Type::Cylinder: {
      // 2-D box SDF in (radial distance, height) coordinates: exact for a capped cylinder.
      const double qr = std::hypot(d.x(), d.y()) - shape.radius_m;
      const double qz = std::abs(d.z()) - 0.5 * shape.height_m;
      return std::hypot(std::max(qr, 0.0), std::max(qz, 0.0)) + std::min(std::max(qr, qz), 0.0);
    }
  }
  return 0.0;
}

Shape readShape(const ConfigNode& node, bool with_center) {
  if (!node.isMap())
    node.fail(with_center ? "expected a map such as {type: box, center: [x, y, z], size: [sx, sy, sz]}"
                          : "expected a map such as {type: cylinder, radius: r, height: h}");
  auto keys = [with_center](std::vector<std::string> k) {
    if (with_center) k.insert(k.begin() + 1, "center");
    return k;
  };
  // Without `type`, check keys against every type's first, so a misspelt `type` reads as the
  // typo it is rather than as a missing key.
  if (!node.has("type")) node.allowOnly(keys({"type", "size", "radius", "height"}));
  Shape s;
  const std::string type = node.required("type").asChoice({"box", "sphere", "cylinder"});
  if (type == "box") {
    node.allowOnly(keys({"type", "size"}));
    s.type = Shape::Type::Box;
    s.size_m = node.required("size").asPositiveVec3();
  } else if (type == "sphere") {
    node.allowOnly(keys({"type", "radius"}));
    s.type = Shape::Type::Sphere;
    s.radius_m = node.required("radius").asPositive();
  } else {
    node.allowOnly(keys({"type", "radius", "height"}));
    s.type = Shape::Type::Cylinder;
    s.radius_m = node.required("radius").asPositive();
    s.height_m = node.required("height").asPositive();
  }
  if (with_center) {
    const ConfigNode c = node.required("center");
    s.center = c.asVec3();
    if (!(s.center.cwiseAbs().maxCoeff() <= kMaxCoordinate_m)) c.fail("must lie within ±100 km (limits.hpp)");
  }
  const double biggest = std::max({s.size_m.maxCoeff(), s.radius_m, s.height_m});
  if (!(biggest <= kMaxSize_m)) node.fail("an obstacle may be at most 100 km in any dimension (limits.hpp)");
  return s;
}

}  // namespace mavplan
