#pragma once
// The improved planner, bidirectional: OMPL's RRTConnect drawing its samples through the
// paper's trajectory-aware refinement (Algorithm 2, trajectory_aware_sampler.hpp) wrapped round
// the space's configured sampler (pair it with mavplan::EllipsoidSampler, the paper's
// X_reduced, as `improved_rrtconnect` in config/planners.yaml does). Both trees grow towards
// each refined sample and the search ends when they meet, so the first solution comes at
// RRT-Connect's speed; the samples, and so the path, follow the target trajectory as the
// paper's planner does. The paper-faithful planner (RRT*, one tree) stays
// mavplan::TrajectoryAwareRRTstar (`improved_rrtstar`).
//
// A thin extension like TrajectoryAwareRRTstar: RRTConnect does all the tree work; this class
// only installs the sampler.
#include <mavplan/planning_context.hpp>

#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include "trajectory_aware_sampler.hpp"

namespace mavplan {

class TrajectoryAwareRRTConnect : public ompl::geometric::RRTConnect {
 public:
  TrajectoryAwareRRTConnect(const ompl::base::SpaceInformationPtr& si, const PlanningContext& context);

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  // Also builds what the obstacle query keeps for the refinement's probe spheres.
  void setup() override;

  const TrajectoryAwareSettings& settings() const { return settings_; }
  // Samples replaced since the last clear(); also the progress property "refined samples INTEGER".
  std::uint64_t refinedSamples() const { return refined_->load(std::memory_order_relaxed); }

 private:
  PlanningContext context_;
  TrajectoryAwareSettings settings_;
  std::shared_ptr<std::atomic<std::uint64_t>> refined_ = std::make_shared<std::atomic<std::uint64_t>>(0);
};

}  // namespace mavplan
