#include <mavplan/octree_range.hpp>
#include <mavplan/world.hpp>

#include "voxel_collider.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace mavplan {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

enum class Kind { Box, Sphere, Cylinder, Octree, Voxels };

const char* kindName(Kind kind) {
  switch (kind) {
    case Kind::Box:
      return "box";
    case Kind::Sphere:
      return "sphere";
    case Kind::Cylinder:
      return "cylinder";
    case Kind::Octree:
      return "octree";
    case Kind::Voxels:
      return "voxels";
  }
  return "obstacle";
}

// One obstacle. The primitive parameters are kept next to the FCL object because
// obstaclesWithin() answers closest points analytically (cheaper and exact).
struct Obstacle {
  Kind kind = Kind::Box;
  std::string name;
  std::size_t index = 0;
  Vec3 center = Vec3::Zero();
  Vec3 half_size = Vec3::Zero();                  // Box
  double radius = 0.0;                            // Sphere, Cylinder
  double half_height = 0.0;                       // Cylinder
  std::shared_ptr<const octomap::OcTree> tree;    // Octree, Voxels
  std::unique_ptr<fcl::CollisionObjectd> object;  // null for an empty octree
};

fcl::Transform3d translation(const Vec3& p) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = p;
  return tf;
}

// The body at `p` as a fresh FCL object. A new object per query keeps const queries free of
// shared mutable state, so any number of threads may query at once.
std::unique_ptr<fcl::CollisionObjectd> makeBodyObject(const Vec3& p, const RobotBody& body) {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  if (body.shape == RobotBody::Shape::Sphere) {
    geometry = std::make_shared<fcl::Sphered>(body.radius_m);
  } else {
    geometry = std::make_shared<fcl::Boxd>(body.size_m);
  }
  return std::make_unique<fcl::CollisionObjectd>(geometry, translation(p));
}

std::unique_ptr<fcl::CollisionObjectd> makeBoxObject(const Vec3& center, const Vec3& size) {
  return std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(size), translation(center));
}

// The exact volume a sphere sweeps along a -> b: a capsule (FCL's capsule axis is local z).
std::unique_ptr<fcl::CollisionObjectd> makeCapsuleObject(const Vec3& a, const Vec3& b, double radius) {
  const Vec3 d = b - a;
  fcl::Transform3d tf = translation(0.5 * (a + b));
  tf.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d).toRotationMatrix();
  return std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Capsuled>(radius, d.norm()), tf);
}

const Obstacle& obstacleOf(const fcl::CollisionObjectd* object) {
  return *static_cast<const Obstacle*>(object->getUserData());
}

// ---- Broadphase callbacks. `query` tells which of the two objects is ours.

struct CollideData {
  const fcl::CollisionObjectd* query = nullptr;
  std::vector<const Obstacle*>* hits = nullptr;  // null: stop at the first hit
  bool hit = false;
};

bool collideCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* raw) {
  auto& data = *static_cast<CollideData*>(raw);
  const fcl::CollisionObjectd* obstacle = o1 == data.query ? o2 : o1;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  if (fcl::collide(obstacle, data.query, request, result) == 0) return false;
  data.hit = true;
  if (data.hits == nullptr) return true;
  data.hits->push_back(&obstacleOf(obstacle));
  return false;
}

struct DistanceData {
  const fcl::CollisionObjectd* query = nullptr;
  bool nearest_points = false;
  double distance = kInfinity;
  Vec3 obstacle_point = Vec3::Zero();
};

bool distanceCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* raw, double& dist) {
  auto& data = *static_cast<DistanceData*>(raw);
  const fcl::CollisionObjectd* obstacle = o1 == data.query ? o2 : o1;
  fcl::DistanceRequestd request(data.nearest_points);
  // GJK on curved shapes (box body vs cylinder) stops early at the default 1e-6 tolerance,
  // off by ~1e-4 m; 1e-9 brings it to ~1e-8. Sphere queries use exact closed forms anyway.
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result;
  // Obstacle first, so nearest_points[0] lies on the obstacle.
  fcl::distance(obstacle, data.query, request, result);
  // min_distance stays at max() when nothing was measured (an octree with no occupied leaf).
  if (result.min_distance < std::numeric_limits<double>::max() && result.min_distance < data.distance) {
    data.distance = result.min_distance;
    data.obstacle_point = result.nearest_points[0];
  }
  dist = data.distance;
  return data.distance <= 0.0;  // FCL reports -1 (or 0) for overlapping shapes
}

// ---- Analytic closest points of primitives (the point itself when inside).

Vec3 closestPointOnBox(const Obstacle& o, const Vec3& p) {
  return p.cwiseMax(o.center - o.half_size).cwiseMin(o.center + o.half_size);
}

Vec3 closestPointOnSphere(const Obstacle& o, const Vec3& p) {
  const Vec3 d = p - o.center;
  const double n = d.norm();
  return n <= o.radius ? p : Vec3(o.center + d * (o.radius / n));
}

Vec3 closestPointOnCylinder(const Obstacle& o, const Vec3& p) {
  Vec3 q = p;
  const Eigen::Vector2d radial = p.head<2>() - o.center.head<2>();
  const double rho = radial.norm();
  if (rho > o.radius) q.head<2>() = o.center.head<2>() + radial * (o.radius / rho);
  q.z() = std::clamp(p.z(), o.center.z() - o.half_height, o.center.z() + o.half_height);
  return q;
}

Vec3 closestPointOnPrimitive(const Obstacle& o, const Vec3& p) {
  if (o.kind == Kind::Sphere) return closestPointOnSphere(o, p);
  if (o.kind == Kind::Cylinder) return closestPointOnCylinder(o, p);
  return closestPointOnBox(o, p);
}

// OctoMap key of a coordinate, clamped to the representable range so a query box that pokes
// out of the tree still iterates over the part inside it.
octomap::OcTreeKey clampedKey(const octomap::OcTree& tree, const Vec3& p) {
  const double res = tree.getResolution();
  const double limit = (32767.0 - 0.5) * res;  // 16-level OctoMap: keys 0..65535, centre 32768
  octomap::OcTreeKey key;
  for (int i = 0; i < 3; ++i) key[i] = tree.coordToKey(std::clamp(p[i], -limit, limit));
  return key;
}

// Occupied voxel centres of `tree` within `radius` of `center`. Pruned leaves are expanded into
// their voxels so the answer does not depend on how the tree happened to be compressed.
void octreeVoxelsWithin(const octomap::OcTree& tree, const Vec3& center, double radius,
                        std::vector<Vec3>& out) {
  const double res = tree.getResolution();
  const Vec3 lo = center.array() - radius;
  const Vec3 hi = center.array() + radius;
  const double r2 = radius * radius;
  for (auto it = tree.begin_leafs_bbx(clampedKey(tree, lo), clampedKey(tree, hi)), end = tree.end_leafs_bbx();
       it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey key = it.getKey();
    const double half = 0.5 * it.getSize();
    Vec3 first, last;  // voxel-centre range of this leaf clipped to the query box
    for (int i = 0; i < 3; ++i) {
      const double c = tree.keyToCoord(key[i], it.getDepth());  // double; getCoordinate() is float
      const double leaf_lo = c - half + 0.5 * res, leaf_hi = c + half - 0.5 * res;
      first[i] = leaf_lo + std::max(0.0, std::ceil((lo[i] - leaf_lo) / res - 1e-9)) * res;
      last[i] = std::min(leaf_hi, hi[i]);
    }
    for (double x = first.x(); x <= last.x() + 1e-9 * res; x += res)
      for (double y = first.y(); y <= last.y() + 1e-9 * res; y += res)
        for (double z = first.z(); z <= last.z() + 1e-9 * res; z += res) {
          const Vec3 v(x, y, z);
          if ((v - center).squaredNorm() <= r2) out.push_back(v);
        }
  }
}

}  // namespace

struct FclWorld::Impl {
  double resolution = 0.1;
  std::vector<std::unique_ptr<Obstacle>> obstacles;  // stable addresses: FCL user data points here

  VoxelCollision voxel_collision = VoxelCollision::Grid;

  // Built lazily on the first query after adding, under a mutex, so concurrent readers never
  // see a half-built structure and never mutate it afterwards (collide/distance are read-only).
  // `manager` holds every obstacle (distances, names); `checks` only those no voxel collider
  // answers, so a pure voxel world makes no FCL call at all in isFree / isSegmentFree.
  mutable fcl::DynamicAABBTreeCollisionManagerd manager;
  mutable fcl::DynamicAABBTreeCollisionManagerd checks;
  mutable std::size_t check_count = 0;
  mutable std::vector<std::unique_ptr<detail::VoxelCollider>> colliders;
  mutable std::mutex manager_mutex;
  mutable std::atomic<bool> manager_stale{false};

  Obstacle& add(Kind kind, const std::string& name) {
    auto o = std::make_unique<Obstacle>();
    o->kind = kind;
    o->index = obstacles.size();
    o->name = name.empty() ? std::string(kindName(kind)) + " " + std::to_string(o->index) : name;
    obstacles.push_back(std::move(o));
    manager_stale.store(true, std::memory_order_release);
    return *obstacles.back();
  }

  void attach(Obstacle& o, std::unique_ptr<fcl::CollisionObjectd> object) {
    object->setUserData(&o);
    o.object = std::move(object);
  }

  void build() const {
    std::vector<fcl::CollisionObjectd*> all, rest;
    colliders.clear();
    for (const auto& o : obstacles) {
      bool on_grid = false;
      if (o->tree && voxel_collision == VoxelCollision::Grid) {
        // Null for an empty tree (nothing to hit) or one too large for a grid (FCL keeps it).
        if (auto c = detail::VoxelCollider::build(*o->tree)) {
          colliders.push_back(std::move(c));
          on_grid = true;
        }
      }
      if (!o->object) continue;
      all.push_back(o->object.get());
      if (!on_grid) rest.push_back(o->object.get());
    }
    manager.clear();
    manager.registerObjects(all);  // top-down build of a balanced tree
    manager.setup();
    checks.clear();
    checks.registerObjects(rest);
    checks.setup();
    check_count = rest.size();
  }

  const fcl::DynamicAABBTreeCollisionManagerd& broadphase() const {
    if (manager_stale.load(std::memory_order_acquire)) {
      std::lock_guard<std::mutex> lock(manager_mutex);
      if (manager_stale.load(std::memory_order_relaxed)) {
        build();
        manager_stale.store(false, std::memory_order_release);
      }
    }
    return manager;
  }

  // Distances by the grid colliders when they answer for every obstacle (a pure voxel world):
  // exact against the voxel boxes, as FCL's are, without FCL's octree descent. Nullopt: ask FCL.
  std::optional<detail::VoxelCollider::Distance> gridDistance(const Vec3& p, const Vec3& half) const {
    broadphase();
    if (colliders.empty() || check_count != 0) return std::nullopt;
    std::optional<detail::VoxelCollider::Distance> best;
    for (const auto& c : colliders) {
      const auto d = c->distanceTo(p, half);
      if (!d) return std::nullopt;
      if (!best) {
        best = d;
        continue;
      }
      best->depth = std::max(best->depth, d->depth);
      if (d->gap < best->gap) {
        best->gap = d->gap;
        best->closest = d->closest;
      }
    }
    return best;
  }

  // The nearest voxel within slack_m by the colliders' feature transforms, when they answer for
  // every obstacle and slack_m covers each one's bound; nullopt: ask gridDistance or FCL.
  std::optional<detail::VoxelCollider::Distance> gridRoughDistance(const Vec3& p, double slack_m) const {
    broadphase();
    if (colliders.empty() || check_count != 0) return std::nullopt;
    std::optional<detail::VoxelCollider::Distance> best;
    for (const auto& c : colliders) {
      if (!(slack_m >= detail::VoxelCollider::kFieldSlack * c->resolution())) return std::nullopt;
      const auto d = c->roughDistanceTo(p);
      if (!d) return std::nullopt;
      if (!best || d->gap < best->gap) best = d;
    }
    return best;
  }

  // The broadphase of the obstacles the colliders do not answer (after broadphase()).
  const fcl::DynamicAABBTreeCollisionManagerd& checkBroadphase() const {
    broadphase();
    return checks;
  }

  bool collides(fcl::CollisionObjectd& query, std::vector<const Obstacle*>* hits = nullptr) const {
    CollideData data;
    data.query = &query;
    data.hits = hits;
    broadphase().collide(&query, &data, collideCallback);
    return data.hit;
  }

  // Collision against the obstacles FCL answers for isFree / isSegmentFree.
  bool checkCollides(fcl::CollisionObjectd& query) const {
    CollideData data;
    data.query = &query;
    checkBroadphase().collide(&query, &data, collideCallback);
    return data.hit;
  }

  // Distance between `query` and the closest obstacle (<= 0 when overlapping; +inf if none).
  DistanceData distance(fcl::CollisionObjectd& query, bool nearest_points) const {
    DistanceData data;
    data.query = &query;
    data.nearest_points = nearest_points;
    broadphase().distance(&query, &data, distanceCallback);
    return data;
  }

  // Box-body sweep: the AABB of the body swept over a sub-segment contains every pose on it.
  // If that cover is free we are done; otherwise halve until a piece is no longer than
  // `spacing`, where a hit is reported. At that size each cover exceeds the true swept volume
  // by at most spacing/2 per axis (each pose lies within spacing/2 of a piece's midpoint), so
  // "not free" can be wrong only within that margin and "free" is never wrong. Checking the
  // coarse cover first makes open space cost one query instead of length/spacing.
  bool boxSweepFree(const Vec3& a, const Vec3& b, const Vec3& size, double spacing) const {
    const Vec3 d = b - a;
    auto cover = makeBoxObject(0.5 * (a + b), size + d.cwiseAbs());
    if (!checkCollides(*cover)) return true;
    if (d.norm() <= spacing) return false;
    const Vec3 mid = 0.5 * (a + b);
    return boxSweepFree(a, mid, size, spacing) && boxSweepFree(mid, b, size, spacing);
  }
};

FclWorld::FclWorld(double resolution_m) : impl_(std::make_unique<Impl>()) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    throw std::invalid_argument("FclWorld: resolution_m must be a positive number");
  impl_->resolution = resolution_m;
}

FclWorld::~FclWorld() = default;

void FclWorld::addBox(const Vec3& center, const Vec3& size_m, const std::string& name) {
  if (!center.allFinite() || !(size_m.array() > 0.0).all() || !size_m.allFinite())
    throw std::invalid_argument("FclWorld::addBox: needs a finite centre and sizes > 0");
  Obstacle& o = impl_->add(Kind::Box, name);
  o.center = center;
  o.half_size = 0.5 * size_m;
  impl_->attach(o, makeBoxObject(center, size_m));
}

void FclWorld::addSphere(const Vec3& center, double radius_m, const std::string& name) {
  if (!center.allFinite() || !(radius_m > 0.0) || !std::isfinite(radius_m))
    throw std::invalid_argument("FclWorld::addSphere: needs a finite centre and a radius > 0");
  Obstacle& o = impl_->add(Kind::Sphere, name);
  o.center = center;
  o.radius = radius_m;
  impl_->attach(o, std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Sphered>(radius_m),
                                                           translation(center)));
}

void FclWorld::addShape(const Shape& shape, const std::string& name) {
  switch (shape.type) {
    case Shape::Type::Box:
      return addBox(shape.center, shape.size_m, name);
    case Shape::Type::Sphere:
      return addSphere(shape.center, shape.radius_m, name);
    case Shape::Type::Cylinder:
      return addCylinder(shape.center, shape.radius_m, shape.height_m, name);
  }
}

void FclWorld::addCylinder(const Vec3& center, double radius_m, double height_m, const std::string& name) {
  if (!center.allFinite() || !(radius_m > 0.0) || !(height_m > 0.0) || !std::isfinite(radius_m + height_m))
    throw std::invalid_argument("FclWorld::addCylinder: needs a finite centre, radius and height > 0");
  Obstacle& o = impl_->add(Kind::Cylinder, name);
  o.center = center;
  o.radius = radius_m;
  o.half_height = 0.5 * height_m;
  // FCL's cylinder axis is its local z, which is what "vertical" means here.
  impl_->attach(o, std::make_unique<fcl::CollisionObjectd>(
                       std::make_shared<fcl::Cylinderd>(radius_m, height_m), translation(center)));
}

void FclWorld::addOctree(std::shared_ptr<const octomap::OcTree> tree, const std::string& name) {
  if (!tree) throw std::invalid_argument("FclWorld::addOctree: null tree");
  Obstacle& o = impl_->add(Kind::Octree, name);
  o.tree = tree;
  // FCL walks occupied leaves only (unknown space has no node, free nodes are skipped). It
  // dereferences the root, so an empty tree is kept out of FCL altogether.
  if (tree->getRoot() != nullptr) {
    impl_->attach(o, std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::OcTreed>(tree),
                                                             fcl::Transform3d::Identity()));
  }
}

std::size_t FclWorld::addVoxels(const std::vector<Vec3>& points, double voxel_size_m,
                                const std::string& name) {
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m))
    throw std::invalid_argument("FclWorld::addVoxels: voxel size must be > 0");
  auto tree = std::make_shared<octomap::OcTree>(voxel_size_m);
  const float occupied = tree->getClampingThresMaxLog();
  std::size_t skipped = 0;
  for (const Vec3& p : points) {
    if (!p.allFinite()) {
      ++skipped;
      continue;
    }
    octomap::OcTreeKey key;
    if (!inOctreeKeyRange(*tree, p.x(), p.y(), p.z()) || !tree->coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
      // Dropping it would silently lose an obstacle; this is usually a unit mistake (mm vs m).
      throw std::out_of_range("FclWorld::addVoxels: point (" + std::to_string(p.x()) + ", " +
                              std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                              ") is outside the OctoMap range at voxel size " + std::to_string(voxel_size_m));
    }
    tree->setNodeValue(key, occupied, /*lazy_eval=*/true);
  }
  tree->updateInnerOccupancy();  // FCL prunes its descent on inner-node occupancy
  tree->prune();
  const std::size_t index = impl_->obstacles.size();
  addOctree(tree, name.empty() ? std::string("voxels ") + std::to_string(index) : name);
  impl_->obstacles.back()->kind = Kind::Voxels;
  return skipped;
}

std::size_t FclWorld::obstacleCount() const { return impl_->obstacles.size(); }

std::vector<std::string> FclWorld::collidingObstacles(const Vec3& position, const RobotBody& body) const {
  std::vector<const Obstacle*> hits;
  auto query = makeBodyObject(position, body);
  impl_->collides(*query, &hits);
  std::sort(hits.begin(), hits.end(),
            [](const Obstacle* x, const Obstacle* y) { return x->index < y->index; });
  hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
  std::vector<std::string> names;
  for (const Obstacle* o : hits) names.push_back(o->name);
  return names;
}

void FclWorld::setVoxelCollision(VoxelCollision mode) {
  impl_->voxel_collision = mode;
  impl_->manager_stale.store(true, std::memory_order_release);
}

VoxelCollision FclWorld::voxelCollision() const { return impl_->voxel_collision; }

void FclWorld::prepare(const RobotBody& body) const {
  impl_->broadphase();
  for (const auto& c : impl_->colliders) c->prepare(body);
}

std::optional<BodyOccupancyGrid> FclWorld::occupancyGrid(const RobotBody& body) const {
  impl_->broadphase();
  if (impl_->colliders.size() != 1 || impl_->check_count != 0) return std::nullopt;
  return impl_->colliders.front()->occupancyGrid(body);
}

bool FclWorld::isFree(const Vec3& position, const RobotBody& body) const {
  if (!position.allFinite()) return false;  // FCL's answer for NaN is arbitrary; never call it free
  impl_->broadphase();
  for (const auto& c : impl_->colliders)
    if (!c->isFree(position, body)) return false;
  if (impl_->check_count == 0) return true;
  auto query = makeBodyObject(position, body);
  return !impl_->checkCollides(*query);
}

bool FclWorld::isSegmentFree(const Vec3& a, const Vec3& b, const RobotBody& body) const {
  if (!a.allFinite() || !b.allFinite()) return false;
  const double length = (b - a).norm();
  if (length < 1e-12) return isFree(a, body);
  impl_->broadphase();
  for (const auto& c : impl_->colliders)
    if (!c->isSegmentFree(a, b, body)) return false;
  if (impl_->check_count == 0) return true;
  if (body.shape == RobotBody::Shape::Sphere) {
    auto capsule = makeCapsuleObject(a, b, body.radius_m);
    return !impl_->checkCollides(*capsule);
  }
  // Spacing: half the finer of the world resolution and the body's smallest half-size, so the
  // conservative margin (<= spacing/2 per axis) stays small next to both.
  const double spacing = std::max(0.5 * std::min(impl_->resolution, 0.5 * body.size_m.minCoeff()), 1e-6);
  return impl_->boxSweepFree(a, b, body.size_m, spacing);
}

bool FclWorld::obstacleNear(const Vec3& position, double distance_m, double slack_m) const {
  const RobotBody ball = RobotBody::sphere(distance_m);
  // As isFree: a NaN is never called clear; nor is anything near a ball of no valid radius.
  if (!position.allFinite() || !(distance_m >= 0.0 && distance_m < kInfinity)) return true;
  impl_->broadphase();
  if (impl_->colliders.empty() || impl_->check_count != 0) return !isFree(position, ball);
  for (const auto& c : impl_->colliders)
    if (!(slack_m >= detail::VoxelCollider::kBandSlack * c->resolution())) return !isFree(position, ball);
  // A cell that is not clear has a voxel within distance_m + the cell's diagonal of any point
  // in it: within the slack.
  for (const auto& c : impl_->colliders)
    if (!c->cellClear(position, ball)) return true;
  return false;
}

double FclWorld::clearance(const Vec3& position, const RobotBody& body) const {
  if (body.shape == RobotBody::Shape::Box) {
    if (const auto d = impl_->gridDistance(position, 0.5 * body.size_m))
      return d->depth > 0.0 ? -d->depth : d->gap;
  }
  if (body.shape == RobotBody::Shape::Sphere) {
    // Centre distance minus radius: exact outside, continuous through contact, and still
    // negative (down to -radius) when the centre is inside an obstacle.
    const auto nearest = nearestObstacle(position);
    return nearest ? nearest->distance_m - body.radius_m : kInfinity;
  }
  auto query = makeBodyObject(position, body);
  const DistanceData d = impl_->distance(*query, false);
  if (d.distance > 0.0) return d.distance;  // +inf when there is nothing to measure against
  // Overlapping: report minus the deepest penetration FCL finds, or 0 if it gives none.
  fcl::CollisionRequestd request(/*num_max_contacts=*/1000, /*enable_contact=*/true);
  double depth = 0.0;
  std::vector<const Obstacle*> hits;
  impl_->collides(*query, &hits);
  for (const Obstacle* o : hits) {
    fcl::CollisionResultd result;
    fcl::collide(o->object.get(), query.get(), request, result);
    for (std::size_t i = 0; i < result.numContacts(); ++i)
      depth = std::max(depth, result.getContact(i).penetration_depth);
  }
  return -depth;
}

std::optional<NearestObstacle> FclWorld::nearestObstacle(const Vec3& position) const {
  if (const auto d = impl_->gridDistance(position, Vec3::Zero()))
    return d->gap == 0.0 ? NearestObstacle{position, 0.0} : NearestObstacle{d->closest, d->gap};
  auto query = makeBodyObject(position, RobotBody::sphere(0.0));
  const DistanceData d = impl_->distance(*query, true);
  if (d.distance == kInfinity) return std::nullopt;
  if (d.distance <= 0.0) return NearestObstacle{position, 0.0};  // inside an obstacle
  return NearestObstacle{d.obstacle_point, (d.obstacle_point - position).norm()};
}

std::optional<NearestObstacle> FclWorld::roughNearestObstacle(const Vec3& position, double slack_m) const {
  if (const auto d = impl_->gridRoughDistance(position, slack_m))
    return d->gap == 0.0 ? NearestObstacle{position, 0.0} : NearestObstacle{d->closest, d->gap};
  return nearestObstacle(position);
}

std::vector<Vec3> FclWorld::obstaclesWithin(const Vec3& center, double radius_m) const {
  std::vector<Vec3> out;
  if (!(radius_m >= 0.0)) return out;
  // The broadphase finds the obstacles touching the query ball; each then gives its points.
  std::vector<const Obstacle*> hits;
  auto ball = makeBodyObject(center, RobotBody::sphere(radius_m));
  impl_->collides(*ball, &hits);
  std::sort(hits.begin(), hits.end(),
            [](const Obstacle* x, const Obstacle* y) { return x->index < y->index; });
  hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
  for (const Obstacle* o : hits) {
    if (o->tree) {
      octreeVoxelsWithin(*o->tree, center, radius_m, out);
      continue;
    }
    const Vec3 p = closestPointOnPrimitive(*o, center);
    // FCL counts touching as contact; keep the exact test here so the radius is honoured.
    if ((p - center).norm() <= radius_m + 1e-9) out.push_back(p);
  }
  return out;
}

double FclWorld::resolution_m() const { return impl_->resolution; }

}  // namespace mavplan
