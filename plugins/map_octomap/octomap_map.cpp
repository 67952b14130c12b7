// mavplan::OctoMapMap: liboctomap's OcTree with its probabilistic ray insertion. After each
// insert the writer copies its tree; the copy, never modified again, is checked through
// FclWorld (FCL's fcl::OcTree), so it shares every collision rule of a static OctoMap world.
#include <mavplan/map.hpp>
#include <mavplan/plugin.hpp>
#include <mavplan/world.hpp>

#include "../map_common/map_snapshot.hpp"

#include <octomap/OcTree.h>

#include <stdexcept>

namespace mavplan {

namespace {

struct OctoParams {
  double resolution_m = 0.2;
  double max_range_m = 0.0;
  double prob_hit = 0.7, prob_miss = 0.4, clamp_min = 0.12, clamp_max = 0.97;
};

class OctoMapMap final : public ObstacleMap {
 public:
  explicit OctoMapMap(const OctoParams& p)
      : resolution_(p.resolution_m),
        max_range_(p.max_range_m > 0.0 ? p.max_range_m : -1.0),
        tree_(p.resolution_m),
        slot_(makeSnapshot()) {
    if (p.prob_hit <= 0.5 || p.prob_miss >= 0.5 || p.clamp_min >= 0.5 || p.clamp_max <= 0.5)
      throw std::invalid_argument(
          "mavplan::OctoMapMap: need prob_hit > 0.5, prob_miss < 0.5, clamp_min < 0.5 < clamp_max");
    tree_.setProbHit(p.prob_hit);
    tree_.setProbMiss(p.prob_miss);
    tree_.setClampingThresMin(p.clamp_min);
    tree_.setClampingThresMax(p.clamp_max);
  }

  void insert(const PointCloud& cloud, const Pose& sensor_pose) override {
    const Vec3& s = sensor_pose.position;
    if (!s.allFinite()) throw std::invalid_argument("mavplan::OctoMapMap::insert: sensor pose is not finite");
    octomap::Pointcloud points;
    points.reserve(cloud.points.size());
    octomap::OcTreeKey key;
    for (const Eigen::Vector3f& q : cloud.points) {
      // NaN would poison OctoMap's ray casting, and points outside its key range cannot be
      // stored (about +-6.5 km at 0.2 m); both are dropped.
      if (!q.allFinite() || !tree_.coordToKeyChecked(q.x(), q.y(), q.z(), key)) continue;
      points.push_back(q.x(), q.y(), q.z());
    }
    tree_.insertPointCloud(points, octomap::point3d(s.x(), s.y(), s.z()), max_range_);
    slot_.publish(makeSnapshot());
  }

  ObstacleQueryPtr snapshot() const override { return slot_.get(); }

 private:
  std::shared_ptr<const ObstacleQuery> makeSnapshot() const {
    auto world = std::make_shared<FclWorld>(resolution_);
    world->addOctree(std::make_shared<const octomap::OcTree>(tree_), "octomap");
    return world;
  }

  double resolution_;
  double max_range_;
  octomap::OcTree tree_;  // writer-only
  maps::SnapshotSlot<ObstacleQuery> slot_;
};

std::vector<ParamSpec> params() {
  return {
      {"resolution_m", ParamType::Double, "0.2", "m", "leaf voxel edge length", 0.001, 100.0, {}},
      {"max_range_m",
       ParamType::Double,
       "0",
       "m",
       "rays longer than this insert free space up to it and no hit; 0 = unlimited",
       0.0,
       std::nullopt,
       {}},
      {"prob_hit", ParamType::Double, "0.7", "", "occupancy probability of a hit", 0.5, 1.0, {}},
      {"prob_miss",
       ParamType::Double,
       "0.4",
       "",
       "occupancy probability of a ray passing through",
       0.0,
       0.5,
       {}},
      {"clamp_min", ParamType::Double, "0.12", "", "lower occupancy clamp", 0.0, 0.5, {}},
      {"clamp_max", ParamType::Double, "0.97", "", "upper occupancy clamp", 0.5, 1.0, {}},
  };
}

}  // namespace

// Inside the namespace so the factory names its types plainly (the entry points are extern "C").
MAVPLAN_PLUGIN("OctoMap map", mapClass("mavplan::OctoMapMap",
                                       "OctoMap OcTree with probabilistic ray insertion, checked through FCL",
                                       params(), [](const ParamValues& v) -> std::unique_ptr<ObstacleMap> {
                                         OctoParams p;
                                         p.resolution_m = v.getDouble("resolution_m");
                                         p.max_range_m = v.getDouble("max_range_m");
                                         p.prob_hit = v.getDouble("prob_hit");
                                         p.prob_miss = v.getDouble("prob_miss");
                                         p.clamp_min = v.getDouble("clamp_min");
                                         p.clamp_max = v.getDouble("clamp_max");
                                         return std::make_unique<OctoMapMap>(p);
                                       }))

}  // namespace mavplan
