#include "trajectory_aware_rrtstar.hpp"

#include <ompl/base/OptimizationObjective.h>

namespace mavplan {

TrajectoryAwareRRTstar::TrajectoryAwareRRTstar(const ompl::base::SpaceInformationPtr& si,
                                               const PlanningContext& context)
    : RRTstar(si), context_(context) {
  setName("TrajectoryAwareRRTstar");
  // Units in the names: these are ours, not OMPL's.
  Planner::declareParam<double>("trigger_distance_m", this, &TrajectoryAwareRRTstar::setTriggerDistance,
                                &TrajectoryAwareRRTstar::getTriggerDistance, "0.:0.1:100.");
  Planner::declareParam<double>("ball_radius_m", this, &TrajectoryAwareRRTstar::setBallRadius,
                                &TrajectoryAwareRRTstar::getBallRadius, "0.01:0.1:100.");
  Planner::declareParam<unsigned>("points_per_attempt", this, &TrajectoryAwareRRTstar::setPointsPerAttempt,
                                  &TrajectoryAwareRRTstar::getPointsPerAttempt, "1:1:1000");
  Planner::declareParam<unsigned>("attempts", this, &TrajectoryAwareRRTstar::setAttempts,
                                  &TrajectoryAwareRRTstar::getAttempts, "0:1:10");
  Planner::declareParam<double>("fail_safe_distance_m", this, &TrajectoryAwareRRTstar::setFailSafeDistance,
                                &TrajectoryAwareRRTstar::getFailSafeDistance, "0.:0.1:100.");
  Planner::declareParam<double>("refine_time_s", this, &TrajectoryAwareRRTstar::setRefineTime,
                                &TrajectoryAwareRRTstar::getRefineTime, "0.:0.1:3600.");
}

std::uint64_t TrajectoryAwareRRTstar::refinedSamples() const {
  return refining_sampler_ ? refining_sampler_->refinedSamples() : 0;
}

ompl::base::PlannerStatus TrajectoryAwareRRTstar::solve(const ompl::base::PlannerTerminationCondition& ptc) {
  checkValidity();
  // RRTstar draws from sampler_ when it is already set (and informed sampling is off), so
  // installing ours here keeps all of RRTstar's tree logic untouched. It wraps the space's
  // configured sampler (e.g. the ellipsoid), so the two modifications compose.
  if (!sampler_ && !getInformedSampling() && !getSampleRejection()) {
    Path3 trajectory = context_.target_trajectory;
    if (trajectory.empty()) trajectory = {context_.start, context_.goal};
    refining_sampler_ = std::make_shared<TrajectoryAwareSampler>(
        si_->getStateSpace().get(), si_->allocStateSampler(), context_.obstacles, context_.robot,
        std::move(trajectory), context_.bounds, settings_);
    sampler_ = refining_sampler_;
  }

  // Phase 1: stop at the first exact solution (any cost satisfies the objective).
  const ompl::base::OptimizationObjectivePtr& objective = pdef_->getOptimizationObjective();
  const ompl::base::Cost configured_threshold = objective->getCostThreshold();
  objective->setCostThreshold(objective->infiniteCost());
  ompl::base::PlannerStatus status = RRTstar::solve(ptc);

  // Phase 2 (optional): keep improving for refine_time_s; no cost is good enough to stop early.
  if (status == ompl::base::PlannerStatus::EXACT_SOLUTION && refine_time_s_ > 0.0 && !ptc()) {
    objective->setCostThreshold(objective->identityCost());
    status = RRTstar::solve(ompl::base::plannerOrTerminationCondition(
        ptc, ompl::base::timedPlannerTerminationCondition(refine_time_s_)));
  }
  objective->setCostThreshold(configured_threshold);
  return status;
}

}  // namespace mavplan
