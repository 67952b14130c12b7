// Lidar ray casting with Intel Embree 3.
//
// Scene layout: a top-level scene of instances. One instance holds every static thing (ground,
// primitives, forest) in one scene built once; each moving obstacle is its own small scene
// (built once, centred at the origin) instanced with a translation that setTime() updates. A
// scan therefore only rebuilds the top level over 1 + movers instances, never the forest.
//
// Boxes and cylinders are triangle meshes; cylinders are prisms whose sides are chosen so the
// surface is at most kTessellationTolerance_m inside the true cylinder (1 mm). Spheres are
// Embree's exact sphere points when the library supports them, else tessellated likewise.
// Rays are traced in packets of 16 (rtcIntersect16): one azimuth's 16 rings share an origin
// and nearly the same direction, the coherent case packets are made for.
#include "gaussian.hpp"

#include <mavplan/sim/lidar.hpp>

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mavplan::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTessellationTolerance_m = 1e-3;

struct Mesh {
  std::vector<float> vertices;  // x, y, z
  std::vector<unsigned> triangles;
  unsigned addVertex(const Vec3& v) {
    vertices.insert(vertices.end(), {float(v.x()), float(v.y()), float(v.z())});
    return unsigned(vertices.size() / 3 - 1);
  }
  void addTriangle(unsigned a, unsigned b, unsigned c) { triangles.insert(triangles.end(), {a, b, c}); }
  void addQuad(unsigned a, unsigned b, unsigned c, unsigned d) {
    addTriangle(a, b, c);
    addTriangle(a, c, d);
  }
};

// Segments so an inscribed polygon of radius r deviates at most the tolerance.
int segmentsFor(double radius_m) {
  if (radius_m <= kTessellationTolerance_m) return 8;
  const double half_angle = std::acos(1.0 - kTessellationTolerance_m / radius_m);
  return std::clamp(int(std::ceil(kPi / half_angle)), 8, 512);
}

void addBox(Mesh& m, const Vec3& c, const Vec3& size) {
  const Vec3 h = 0.5 * size;
  unsigned v[8];
  for (int i = 0; i < 8; ++i)
    v[i] =
        m.addVertex(c + Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  m.addQuad(v[0], v[2], v[3], v[1]);  // -z
  m.addQuad(v[4], v[5], v[7], v[6]);  // +z
  m.addQuad(v[0], v[1], v[5], v[4]);  // -y
  m.addQuad(v[2], v[6], v[7], v[3]);  // +y
  m.addQuad(v[0], v[4], v[6], v[2]);  // -x
  m.addQuad(v[1], v[3], v[7], v[5]);  // +x
}

void addCylinder(Mesh& m, const Vec3& c, double r, double h) {
  const int n = segmentsFor(r);
  const unsigned bottom_center = m.addVertex(c - Vec3(0, 0, h / 2)),
                 top_center = m.addVertex(c + Vec3(0, 0, h / 2));
  const unsigned first = unsigned(m.vertices.size() / 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    const Vec3 rim(c.x() + r * std::cos(a), c.y() + r * std::sin(a), 0.0);
    m.addVertex(Vec3(rim.x(), rim.y(), c.z() - h / 2));
    m.addVertex(Vec3(rim.x(), rim.y(), c.z() + h / 2));
  }
  for (int i = 0; i < n; ++i) {
    const unsigned b0 = first + 2 * i, t0 = b0 + 1, b1 = first + 2 * ((i + 1) % n), t1 = b1 + 1;
    m.addQuad(b0, b1, t1, t0);
    m.addTriangle(bottom_center, b1, b0);
    m.addTriangle(top_center, t0, t1);
  }
}

void addSphereMesh(Mesh& m, const Vec3& c, double r) {
  const int n = segmentsFor(r), rings = std::max(4, n / 2);
  // Circumscribed slightly so flat faces stay within tolerance of the true surface on both sides.
  const unsigned south = m.addVertex(c - Vec3(0, 0, r)), north = m.addVertex(c + Vec3(0, 0, r));
  const unsigned first = unsigned(m.vertices.size() / 3);
  for (int j = 1; j < rings; ++j) {
    const double polar = kPi * j / rings;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * i / n;
      m.addVertex(c +
                  r * Vec3(std::sin(polar) * std::cos(a), std::sin(polar) * std::sin(a), -std::cos(polar)));
    }
  }
  auto at = [&](int j, int i) { return first + unsigned((j - 1) * n + (i % n)); };
  for (int i = 0; i < n; ++i) {
    m.addTriangle(south, at(1, i + 1), at(1, i));
    m.addTriangle(north, at(rings - 1, i), at(rings - 1, i + 1));
    for (int j = 1; j < rings - 1; ++j) m.addQuad(at(j, i), at(j, i + 1), at(j + 1, i + 1), at(j + 1, i));
  }
}

}  // namespace

struct Lidar::Impl {
  LidarConfig config;
  int azimuth_count = 0;
  std::vector<Eigen::Vector3f> directions;  // sensor frame, azimuth-major, ring-minor
  std::vector<MovingObstacle> movers;
  Gaussian noise;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  RTCScene static_scene = nullptr;
  std::vector<RTCScene> mover_scenes;
  std::vector<RTCGeometry> mover_instances;
  bool points_supported = false;
  std::string error;  // set by Embree's error callback

  explicit Impl(std::uint64_t seed) : noise(seed) {}

  void check(const char* what) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE)
      throw std::runtime_error(std::string("lidar: Embree failed in ") + what + ": " +
                               (error.empty() ? "error " + std::to_string(int(e)) : error));
  }

  void attachMesh(RTCScene scene, const Mesh& mesh) {
    if (mesh.triangles.empty()) return;
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertices.size() / 3));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size() / 3));
    check("allocating a mesh");
    std::copy(mesh.vertices.begin(), mesh.vertices.end(), v);
    std::copy(mesh.triangles.begin(), mesh.triangles.end(), t);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }

  void attachSpheres(RTCScene scene, const std::vector<Shape>& spheres) {
    if (spheres.empty()) return;
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                          4 * sizeof(float), spheres.size()));
    check("allocating spheres");
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      v[4 * i + 0] = float(spheres[i].center.x());
      v[4 * i + 1] = float(spheres[i].center.y());
      v[4 * i + 2] = float(spheres[i].center.z());
      v[4 * i + 3] = float(spheres[i].radius_m);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }

  // A scene of `shapes` (committed).
  RTCScene buildScene(const std::vector<Shape>& shapes, const Mesh* extra) {
    RTCScene scene = rtcNewScene(device);
    Mesh mesh;
    if (extra) mesh = *extra;
    std::vector<Shape> spheres;
    for (const Shape& s : shapes) {
      switch (s.type) {
        case Shape::Type::Box:
          addBox(mesh, s.center, s.size_m);
          break;
        case Shape::Type::Cylinder:
          addCylinder(mesh, s.center, s.radius_m, s.height_m);
          break;
        case Shape::Type::Sphere:
          if (points_supported)
            spheres.push_back(s);
          else
            addSphereMesh(mesh, s.center, s.radius_m);
          break;
      }
    }
    attachMesh(scene, mesh);
    attachSpheres(scene, spheres);
    rtcCommitScene(scene);
    check("building a scene");
    return scene;
  }

  RTCGeometry addInstance(RTCScene scene) {
    RTCGeometry inst = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, scene);
    rtcSetGeometryTimeStepCount(inst, 1);
    const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcCommitGeometry(inst);
    rtcAttachGeometry(top, inst);
    return inst;  // the caller keeps this reference
  }

  ~Impl() {
    for (RTCGeometry g : mover_instances) rtcReleaseGeometry(g);
    for (RTCScene s : mover_scenes) rtcReleaseScene(s);
    if (static_scene) rtcReleaseScene(static_scene);
    if (top) rtcReleaseScene(top);
    if (device) rtcReleaseDevice(device);
  }
};

Lidar::Lidar(const World& world, const LidarConfig& config, std::uint64_t noise_seed)
    : impl_(std::make_unique<Impl>(noise_seed)) {
  Impl& d = *impl_;
  if (config.rings < 1 || config.rings > 1024)
    throw std::invalid_argument("lidar: rings must be in [1, 1024]");
  if (!(config.azimuth_resolution_deg > 0.0 && config.azimuth_resolution_deg <= 360.0))
    throw std::invalid_argument("lidar: azimuth_resolution_deg must be in (0, 360]");
  if (!(config.max_range_m > config.min_range_m && config.min_range_m >= 0.0))
    throw std::invalid_argument("lidar: need 0 <= min_range_m < max_range_m");
  if (!(config.max_elevation_deg >= config.min_elevation_deg && config.min_elevation_deg >= -90.0 &&
        config.max_elevation_deg <= 90.0))
    throw std::invalid_argument("lidar: need -90 <= min_elevation_deg <= max_elevation_deg <= 90");
  if (!(config.range_noise_m >= 0.0)) throw std::invalid_argument("lidar: range_noise_m must be >= 0");
  d.config = config;
  d.movers = world.moving_obstacles;
  d.azimuth_count = std::max(1, int(std::lround(360.0 / config.azimuth_resolution_deg)));
  d.directions.reserve(std::size_t(d.azimuth_count) * config.rings);
  for (int a = 0; a < d.azimuth_count; ++a) {
    const double az = 2 * kPi * a / d.azimuth_count;
    for (int r = 0; r < config.rings; ++r) {
      const double el = ringElevationDeg(r) * kPi / 180.0;
      d.directions.emplace_back(float(std::cos(el) * std::cos(az)), float(std::cos(el) * std::sin(az)),
                                float(std::sin(el)));
    }
  }

  // One thread: the simulator already runs beside the planner on few cores, and scans are
  // cheap; Embree's own thread pool would only compete with them.
  d.device = rtcNewDevice("threads=1");
  if (!d.device)
    throw std::runtime_error("lidar: rtcNewDevice failed (error " +
                             std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(
      d.device, [](void* user, RTCError, const char* message) { static_cast<Impl*>(user)->error = message; },
      &d);
  d.points_supported = rtcGetDeviceProperty(d.device, RTC_DEVICE_PROPERTY_POINT_GEOMETRY_SUPPORTED) != 0;

  Mesh ground;
  if (world.ground) {
    // Large enough that no ray within max range from anywhere in the bounds leaves it.
    const double e = config.max_range_m + 1.0;
    const Vec3 lo = world.bounds.min - Vec3(e, e, 0), hi = world.bounds.max + Vec3(e, e, 0);
    const unsigned a = ground.addVertex(Vec3(lo.x(), lo.y(), 0)),
                   b = ground.addVertex(Vec3(hi.x(), lo.y(), 0)),
                   c = ground.addVertex(Vec3(hi.x(), hi.y(), 0)),
                   dd = ground.addVertex(Vec3(lo.x(), hi.y(), 0));
    ground.addQuad(a, b, c, dd);
  }
  d.top = rtcNewScene(d.device);
  rtcSetSceneFlags(d.top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(d.top, RTC_BUILD_QUALITY_LOW);
  d.static_scene = d.buildScene(world.static_obstacles, &ground);
  rtcReleaseGeometry(d.addInstance(d.static_scene));  // the top scene keeps it
  for (const MovingObstacle& m : world.moving_obstacles) {
    d.mover_scenes.push_back(d.buildScene({m.shape.movedTo(Vec3::Zero())}, nullptr));
    d.mover_instances.push_back(d.addInstance(d.mover_scenes.back()));
  }
  setTime(0.0);
}

Lidar::~Lidar() = default;

void Lidar::setTime(double t_s) {
  Impl& d = *impl_;
  for (std::size_t i = 0; i < d.movers.size(); ++i) {
    const Vec3 c = motionPosition(d.movers[i].motion, t_s);
    const float xfm[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, float(c.x()), float(c.y()), float(c.z())};
    rtcSetGeometryTransform(d.mover_instances[i], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(d.mover_instances[i]);
  }
  rtcCommitScene(d.top);
  d.check("updating moving obstacles");
}

PointCloud Lidar::scan(const Pose& sensor_pose, double stamp_s) {
  Impl& d = *impl_;
  PointCloud cloud;
  cloud.stamp_s = stamp_s;
  cloud.points.reserve(d.directions.size() / 2);
  const Eigen::Matrix3f R = sensor_pose.orientation.normalized().toRotationMatrix().cast<float>();
  const Eigen::Vector3f o = sensor_pose.position.cast<float>();

  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;

  const std::size_t n = d.directions.size();
  for (std::size_t base = 0; base < n; base += 16) {
    RTCRayHit16 rh;  // RTC_ALIGN(64) in the header
    alignas(64) int valid[16];
    for (int i = 0; i < 16; ++i) {
      const std::size_t k = base + i;
      valid[i] = k < n ? -1 : 0;
      const Eigen::Vector3f dir = k < n ? Eigen::Vector3f(R * d.directions[k]) : Eigen::Vector3f::UnitX();
      rh.ray.org_x[i] = o.x();
      rh.ray.org_y[i] = o.y();
      rh.ray.org_z[i] = o.z();
      rh.ray.dir_x[i] = dir.x();
      rh.ray.dir_y[i] = dir.y();
      rh.ray.dir_z[i] = dir.z();
      rh.ray.tnear[i] = 0.0f;  // a hit inside the blind zone still blocks the ray
      rh.ray.tfar[i] = float(d.config.max_range_m);
      rh.ray.time[i] = 0.0f;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = unsigned(i);
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, d.top, &context, &rh);
    for (int i = 0; i < 16; ++i) {
      if (!valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
      const double range = double(rh.ray.tfar[i]) + d.noise.next(d.config.range_noise_m);
      if (range < d.config.min_range_m || range > d.config.max_range_m) continue;
      cloud.points.push_back(d.directions[base + i] * float(range));
    }
  }
  d.check("tracing rays");
  return cloud;
}

std::size_t Lidar::raysPerScan() const { return impl_->directions.size(); }
int Lidar::azimuthCount() const { return impl_->azimuth_count; }
const LidarConfig& Lidar::config() const { return impl_->config; }

double Lidar::ringElevationDeg(int ring) const {
  const LidarConfig& c = impl_->config;
  if (c.rings == 1) return 0.5 * (c.min_elevation_deg + c.max_elevation_deg);
  return c.min_elevation_deg + (c.max_elevation_deg - c.min_elevation_deg) * ring / (c.rings - 1);
}

}  // namespace mavplan::sim
