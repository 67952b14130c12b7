#pragma once
// The paper's improved RRT* planner (Kulathunga et al., Algorithm 3 with Algorithm 2): OMPL's
// RRT* whose samples near obstacles are pulled to free points beside the target trajectory
// (see trajectory_aware_sampler.hpp), stopping at the first exact solution by default (the
// paper plans for feasibility in real time) or refining for refine_time_s more.
//
// Like OMPL's InformedRRTstar this is a thin extension: RRTstar does all the tree work; this
// class only chooses the sampler and the termination. Pair it with mavplan::EllipsoidSampler
// (the paper's X_reduced) in the registry for the full improved planner.
#include <mavplan/planning_context.hpp>

#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "trajectory_aware_sampler.hpp"

namespace mavplan {

class TrajectoryAwareRRTstar : public ompl::geometric::RRTstar {
 public:
  TrajectoryAwareRRTstar(const ompl::base::SpaceInformationPtr& si, const PlanningContext& context);

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;

  void setTriggerDistance(double d) { settings_.trigger_distance_m = d; }
  double getTriggerDistance() const { return settings_.trigger_distance_m; }
  void setBallRadius(double r) { settings_.ball_radius_m = r; }
  double getBallRadius() const { return settings_.ball_radius_m; }
  void setPointsPerAttempt(unsigned n) { settings_.points_per_attempt = n; }
  unsigned getPointsPerAttempt() const { return settings_.points_per_attempt; }
  void setAttempts(unsigned n) { settings_.attempts = n; }
  unsigned getAttempts() const { return settings_.attempts; }
  void setFailSafeDistance(double d) { settings_.fail_safe_distance_m = d; }
  double getFailSafeDistance() const { return settings_.fail_safe_distance_m; }
  void setRefineTime(double t) { refine_time_s_ = t; }
  double getRefineTime() const { return refine_time_s_; }

  // Samples replaced by trajectory-aware candidates in the last solve().
  std::uint64_t refinedSamples() const;

 private:
  PlanningContext context_;
  TrajectoryAwareSettings settings_;
  double refine_time_s_ = 0.0;
  std::shared_ptr<TrajectoryAwareSampler> refining_sampler_;
};

}  // namespace mavplan
