#pragma once
// The paper's Algorithm 2 ("selecting a proper x_nearest while considering the trajectory"),
// as a refinement of each drawn sample: when a sample lies near an obstacle, it is replaced by
// a free point near the target trajectory's closest point to that obstacle, farther than
// fail_safe_distance_m from every obstacle (centre distance; the paper only measures it from the
// triggering obstacle point, which leaves no clearance in clutter). The planner then connects it
// to its nearest *tree vertex* as usual. (The authors' code returned the refined point itself as
// x_nearest, a point not in the tree, and so connected segments that were never
// collision-checked; keeping OMPL's invariant that x_nearest is a vertex avoids that.)
#include <mavplan/fast_random.hpp>
#include <mavplan/obstacle_query.hpp>

#include <ompl/base/GenericParam.h>
#include <ompl/base/StateSampler.h>

#include <atomic>
#include <cstdint>
#include <memory>

namespace mavplan {

struct TrajectoryAwareSettings {
  double trigger_distance_m = 1.0;    // refine samples closer than this to an obstacle
  double ball_radius_m = 4.0;         // first candidate ball radius around the trajectory point
  unsigned points_per_attempt = 10;   // candidates per ball
  unsigned attempts = 2;              // times the radius doubles after the first ball
  double fail_safe_distance_m = 0.5;  // candidates must be farther than this from any obstacle
  // The obstacle point that places the candidate ball may be this much farther than the nearest
  // one, and the trigger and fail-safe balls are judged within it: lets a voxel world answer from
  // its distance field and one bit of a dilation (O(1)) instead of exact searches.
  double obstacle_slack_m = 0.5;
};

// Declares the refinement's parameters (trigger_distance_m, ball_radius_m, points_per_attempt,
// attempts, fail_safe_distance_m, obstacle_slack_m) on a planner's ParamSet, bound to `settings`, which must
// outlive it (both planners pass their own member).
void declareTrajectoryAwareParams(ompl::base::ParamSet& params, TrajectoryAwareSettings& settings);

// Builds what the refinement's queries use on `obstacles` (the probe spheres' dilations, the
// distance field) now, in a planner's setup(), so the timed solve does not pay for it.
void prepareTrajectoryAwareQueries(const ObstacleQuery& obstacles, const TrajectoryAwareSettings& settings,
                                   const Vec3& near);

class TrajectoryAwareSampler : public ompl::base::StateSampler {
 public:
  // `refined_counter`, when given, is incremented for every refined sample (shared with the
  // planner, which reports it as a progress property that other threads may poll).
  TrajectoryAwareSampler(const ompl::base::StateSpace* space, ompl::base::StateSamplerPtr inner,
                         ObstacleQueryPtr obstacles, RobotBody body, Path3 trajectory, Aabb bounds,
                         TrajectoryAwareSettings settings,
                         std::shared_ptr<std::atomic<std::uint64_t>> refined_counter = nullptr);

  void sampleUniform(ompl::base::State* state) override;
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override {
    inner_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev) override {
    inner_->sampleGaussian(state, mean, stdDev);
  }

  // How many samples were replaced by a trajectory-aware candidate (for tests and reports).
  std::uint64_t refinedSamples() const { return refined_->load(std::memory_order_relaxed); }

 private:
  ompl::base::StateSamplerPtr inner_;
  ObstacleQueryPtr obstacles_;
  RobotBody body_;
  Path3 trajectory_;
  Aabb bounds_;
  TrajectoryAwareSettings settings_;
  FastRandom candidates_;  // the ball candidates' stream, seeded from rng_ (fast_random.hpp)
  std::shared_ptr<std::atomic<std::uint64_t>> refined_;
};

}  // namespace mavplan
