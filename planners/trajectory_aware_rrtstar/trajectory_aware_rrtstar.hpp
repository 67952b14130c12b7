#pragma once
// The paper's improved RRT* planner (Kulathunga et al., Algorithm 3 with Algorithm 2): OMPL's
// RRT* whose samples near obstacles are pulled to free points beside the target trajectory
// (see trajectory_aware_sampler.hpp), stopping at the first exact solution by default (the
// paper plans for feasibility in real time) or refining for refine_time_s more. It stops at
// the first solution whatever the caller's condition allows, so `termination: time_limit`
// means "first solution + refine_time_s, within the limit"; with mavplan's default
// `termination: first_solution` the caller's condition itself ends at the first solution, so
// refine_time_s has no time to run (solve() warns).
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
  void clear() override;
  // Also builds what the obstacle query keeps for the refinement's probe spheres (the voxel
  // grid's dilations), so the timed solve() does not.
  void setup() override;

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

  // Samples replaced by trajectory-aware candidates since the last clear() (a new planner
  // starts at 0). Also the planner progress property "refined samples INTEGER", so callers
  // holding only an ompl::base::Planner (and OMPL's Benchmark) can read it.
  std::uint64_t refinedSamples() const;

 private:
  PlanningContext context_;
  TrajectoryAwareSettings settings_;
  double refine_time_s_ = 0.0;
  std::shared_ptr<TrajectoryAwareSampler> refining_sampler_;
  // Shared with the sampler; atomic because progress properties may be polled from another
  // thread while solve() runs.
  std::shared_ptr<std::atomic<std::uint64_t>> refined_ = std::make_shared<std::atomic<std::uint64_t>>(0);
};

}  // namespace mavplan
