#include "trajectory_aware_rrtconnect.hpp"

#include <string>

namespace mavplan {

TrajectoryAwareRRTConnect::TrajectoryAwareRRTConnect(const ompl::base::SpaceInformationPtr& si,
                                                     const PlanningContext& context)
    : RRTConnect(si), context_(context) {
  setName("TrajectoryAwareRRTConnect");
  declareTrajectoryAwareParams(params(), settings_);
  addPlannerProgressProperty("refined samples INTEGER", [this] { return std::to_string(refinedSamples()); });
}

void TrajectoryAwareRRTConnect::setup() {
  RRTConnect::setup();
  if (!context_.obstacles) return;
  prepareTrajectoryAwareQueries(*context_.obstacles, settings_, context_.start);
}

void TrajectoryAwareRRTConnect::clear() {
  RRTConnect::clear();  // drops sampler_, so the next solve() installs a fresh refining sampler
  refined_->store(0, std::memory_order_relaxed);
}

ompl::base::PlannerStatus TrajectoryAwareRRTConnect::solve(
    const ompl::base::PlannerTerminationCondition& ptc) {
  checkValidity();
  // RRTConnect draws from sampler_ and only allocates one when it is unset: installing ours
  // here leaves its tree logic untouched, and ours wraps the space's configured sampler.
  if (!sampler_) {
    Path3 trajectory = context_.target_trajectory;
    if (trajectory.empty()) trajectory = {context_.start, context_.goal};
    sampler_ = std::make_shared<TrajectoryAwareSampler>(
        si_->getStateSpace().get(), si_->allocStateSampler(), context_.obstacles, context_.robot,
        std::move(trajectory), context_.bounds, settings_, refined_);
  }
  return RRTConnect::solve(ptc);
}

}  // namespace mavplan
