#include "trajectory_aware_rrtstar.hpp"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/util/Console.h>

#include <string>

namespace mavplan {

TrajectoryAwareRRTstar::TrajectoryAwareRRTstar(const ompl::base::SpaceInformationPtr& si,
                                               const PlanningContext& context)
    : RRTstar(si), context_(context) {
  setName("TrajectoryAwareRRTstar");
  declareTrajectoryAwareParams(params(), settings_);
  Planner::declareParam<double>("refine_time_s", this, &TrajectoryAwareRRTstar::setRefineTime,
                                &TrajectoryAwareRRTstar::getRefineTime, "0.:0.1:3600.");
  addPlannerProgressProperty("refined samples INTEGER", [this] { return std::to_string(refinedSamples()); });
}

std::uint64_t TrajectoryAwareRRTstar::refinedSamples() const {
  return refined_->load(std::memory_order_relaxed);
}

void TrajectoryAwareRRTstar::setup() {
  RRTstar::setup();
  if (!context_.obstacles) return;
  prepareTrajectoryAwareQueries(*context_.obstacles, settings_, context_.start);
}

void TrajectoryAwareRRTstar::clear() {
  RRTstar::clear();  // drops sampler_, so the next solve() installs a fresh refining sampler
  refining_sampler_.reset();
  refined_->store(0, std::memory_order_relaxed);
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
        std::move(trajectory), context_.bounds, settings_, refined_);
    sampler_ = refining_sampler_;
  }

  // Phase 1: stop at the first exact solution (any cost satisfies the objective).
  const ompl::base::OptimizationObjectivePtr& objective = pdef_->getOptimizationObjective();
  const ompl::base::Cost configured_threshold = objective->getCostThreshold();
  objective->setCostThreshold(objective->infiniteCost());
  // RRTstar::solve calls terminate() on the condition it is given once it has a solution, which
  // would end the caller's `ptc` for good (and phase 2 with it): give it a wrapper of its own.
  const ompl::base::PlannerTerminationCondition phase1([&ptc] { return ptc(); });
  ompl::base::PlannerStatus status = RRTstar::solve(phase1);

  // Phase 2 (optional): keep improving for refine_time_s; no cost is good enough to stop early.
  if (status == ompl::base::PlannerStatus::EXACT_SOLUTION && refine_time_s_ > 0.0) {
    if (!ptc()) {
      objective->setCostThreshold(objective->identityCost());
      status = RRTstar::solve(ompl::base::plannerOrTerminationCondition(
          ptc, ompl::base::timedPlannerTerminationCondition(refine_time_s_)));
    } else if (!objective->isFinite(configured_threshold)) {
      // The caller asked for the first solution (mavplan's `termination: first_solution` sets
      // an infinite threshold and also ends the caller's condition at the first exact solution),
      // so there is no time left to refine in: say so rather than ignore the parameter silently.
      OMPL_WARN(
          "%s: refine_time_s = %g ignored: the caller stops at the first solution "
          "(use `termination: time_limit` to refine)",
          getName().c_str(), refine_time_s_);
    }
  }
  objective->setCostThreshold(configured_threshold);
  return status;
}

}  // namespace mavplan
