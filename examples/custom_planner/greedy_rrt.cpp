#include "greedy_rrt.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/tools/config/SelfConfig.h>

#include <limits>
#include <vector>

namespace example {

namespace ob = ompl::base;

GreedyRRT::GreedyRRT(const ob::SpaceInformationPtr& si) : ob::Planner(si, "GreedyRRT") {
  specs_.approximateSolutions = true;
  specs_.directed = true;
  // Declared parameters are what mavplan validates and sets from a registry's `params:` (and
  // what `mavplan plugins` lists). The last argument is OMPL's range suggestion "low:step:high".
  declareParam<double>("range", this, &GreedyRRT::setRange, &GreedyRRT::getRange, "0.:1.:10000.");
  declareParam<double>("connect_range", this, &GreedyRRT::setConnectRange, &GreedyRRT::getConnectRange,
                       "0.:1.:10000.");
}

GreedyRRT::~GreedyRRT() { freeMemory(); }

void GreedyRRT::setup() {
  ob::Planner::setup();
  ompl::tools::SelfConfig config(si_, getName());
  config.configurePlannerRange(range_);  // 0 becomes a fraction of the space's extent
  if (!tree_) tree_.reset(ompl::tools::SelfConfig::getDefaultNearestNeighbors<Motion*>(this));
  tree_->setDistanceFunction(
      [this](const Motion* a, const Motion* b) { return si_->distance(a->state, b->state); });
}

void GreedyRRT::clear() {
  ob::Planner::clear();
  sampler_.reset();
  freeMemory();
  if (tree_) tree_->clear();
}

void GreedyRRT::freeMemory() {
  if (!tree_) return;
  std::vector<Motion*> motions;
  tree_->list(motions);
  for (Motion* m : motions) {
    si_->freeState(m->state);
    delete m;
  }
  tree_->clear();
}

GreedyRRT::Motion* GreedyRRT::addMotion(const ob::State* state, Motion* parent) {
  auto* motion = new Motion{si_->cloneState(state), parent};
  tree_->add(motion);
  return motion;
}

ob::PlannerStatus GreedyRRT::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  ob::Goal* goal = pdef_->getGoal().get();
  if (!dynamic_cast<ob::GoalSampleableRegion*>(goal)) {
    OMPL_ERROR("%s: the goal must be sampleable (a goal state or region) to connect to it",
               getName().c_str());
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  while (const ob::State* start = pis_.nextStart()) addMotion(start, nullptr);
  if (tree_->size() == 0) {
    OMPL_ERROR("%s: no valid start state", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  const ob::State* goal_state = pis_.nextGoal(ptc);
  if (!goal_state) {
    OMPL_ERROR("%s: no valid goal state", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }
  if (!sampler_) sampler_ = si_->allocStateSampler();  // the configured sampler, if any

  Motion* solution = nullptr;
  Motion* closest = nullptr;  // for an approximate solution
  double closest_distance = std::numeric_limits<double>::infinity();
  Motion sample{si_->allocState(), nullptr};
  ob::State* steered = si_->allocState();
  while (!ptc && !solution) {
    sampler_->sampleUniform(sample.state);
    Motion* near = tree_->nearest(&sample);
    const double d = si_->distance(near->state, sample.state);
    const ob::State* target = sample.state;
    if (d > range_) {
      si_->getStateSpace()->interpolate(near->state, sample.state, range_ / d, steered);
      target = steered;
    }
    if (!si_->checkMotion(near->state, target)) continue;
    Motion* motion = addMotion(target, near);

    double goal_distance = 0.0;
    if (goal->isSatisfied(motion->state, &goal_distance)) {
      solution = motion;
      break;
    }
    if (goal_distance < closest_distance) closest_distance = goal_distance, closest = motion;
    // The greedy step: straight to the goal.
    const bool in_reach = connect_range_ <= 0.0 || si_->distance(motion->state, goal_state) <= connect_range_;
    if (in_reach && si_->checkMotion(motion->state, goal_state)) solution = addMotion(goal_state, motion);
  }
  si_->freeState(sample.state);
  si_->freeState(steered);

  const bool approximate = !solution;
  Motion* last = solution ? solution : closest;
  if (!last) return ob::PlannerStatus::TIMEOUT;
  std::vector<const ob::State*> states;
  for (const Motion* m = last; m; m = m->parent) states.push_back(m->state);
  auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
  for (auto it = states.rbegin(); it != states.rend(); ++it) path->append(*it);
  pdef_->addSolutionPath(path, approximate, approximate ? closest_distance : 0.0, getName());
  return approximate ? ob::PlannerStatus::APPROXIMATE_SOLUTION : ob::PlannerStatus::EXACT_SOLUTION;
}

void GreedyRRT::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!tree_) return;
  std::vector<Motion*> motions;
  tree_->list(motions);
  for (const Motion* m : motions) {
    if (m->parent)
      data.addEdge(ob::PlannerDataVertex(m->parent->state), ob::PlannerDataVertex(m->state));
    else
      data.addStartVertex(ob::PlannerDataVertex(m->state));
  }
}

}  // namespace example
