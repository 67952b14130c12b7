#pragma once
// A synthetic spinning lidar for tests: rays of a VLP-16-like sensor cast against analytic
// primitives (a horizontal ground plane, vertical cylinders, axis-aligned boxes). Each return
// carries the id of what it hit, so a test can score a segmentation against the truth.
#include <mavplan/geometry.hpp>
#include <mavplan/map.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace mavplan::test {

struct LidarScene {
  double ground_z = 0.0;
  struct Pole {
    Vec3 base;  // centre of the bottom face
    double radius_m, height_m;
  };
  std::vector<Pole> poles;
  std::vector<Aabb> boxes;

  enum Hit : int { kNone = -1, kGround = 0, kPole = 1, kBox = 2 };

  // Distance along unit `d` from `o` to the first surface, and what it is.
  std::pair<double, int> cast(const Vec3& o, const Vec3& d, double max_range_m) const {
    double best = max_range_m;
    int what = kNone;
    if (d.z() < -1e-12) {
      const double t = (ground_z - o.z()) / d.z();
      if (t > 0 && t < best) best = t, what = kGround;
    }
    for (const Pole& p : poles) {  // infinite vertical cylinder, then clip to its height
      const double ox = o.x() - p.base.x(), oy = o.y() - p.base.y();
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a < 1e-12) continue;
      const double b = 2 * (ox * d.x() + oy * d.y()), c = ox * ox + oy * oy - p.radius_m * p.radius_m;
      const double disc = b * b - 4 * a * c;
      if (disc < 0) continue;
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const double z = o.z() + t * d.z();
      if (t > 0 && t < best && z >= p.base.z() && z <= p.base.z() + p.height_m) best = t, what = kPole;
    }
    for (const Aabb& box : boxes) {  // slab method
      double t0 = 0, t1 = best;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          hit = o[a] >= box.min[a] && o[a] <= box.max[a];
          continue;
        }
        double ta = (box.min[a] - o[a]) / d[a], tb = (box.max[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit && t0 > 0 && t0 < best) best = t0, what = kBox;
    }
    return {best, what};
  }
};

struct SyntheticScan {
  PointCloud sensor_frame;  // returns in the sensor frame
  std::vector<int> hit;     // LidarScene::Hit of each return
};

// One revolution: `rings` rings evenly from min to max elevation, one ray per azimuth step at
// the centre of its column. Rays that hit nothing within max_range_m give no return.
inline SyntheticScan scanScene(const LidarScene& scene, const Pose& sensor, int rings = 16,
                               double min_elevation_deg = -15, double max_elevation_deg = 15,
                               double azimuth_resolution_deg = 0.2, double max_range_m = 100) {
  SyntheticScan out;
  const Eigen::Matrix3d r = sensor.orientation.normalized().toRotationMatrix();
  const int columns = static_cast<int>(std::lround(360.0 / azimuth_resolution_deg));
  for (int ring = 0; ring < rings; ++ring) {
    const double e = (min_elevation_deg +
                      (rings > 1 ? ring * (max_elevation_deg - min_elevation_deg) / (rings - 1) : 0.0)) *
                     M_PI / 180.0;
    for (int col = 0; col < columns; ++col) {
      const double a = (-180.0 + (col + 0.5) * azimuth_resolution_deg) * M_PI / 180.0;
      const Vec3 d_sensor(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      const auto [t, what] = scene.cast(sensor.position, r * d_sensor, max_range_m);
      if (what == LidarScene::kNone) continue;
      out.sensor_frame.points.push_back((t * d_sensor).cast<float>());
      out.hit.push_back(what);
    }
  }
  return out;
}

}  // namespace mavplan::test
