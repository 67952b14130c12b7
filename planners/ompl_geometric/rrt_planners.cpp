// The RRT family.
//
// Not offered: LazyLBTRRT. In OMPL 1.5.2 it aborts the whole process, intermittently, on an
// assertion in LPAstarOnGraph::removeEdge (`v != source_->getId()`; Debian's libompl keeps
// assertions) in worlds with obstacles: 2 to 6 of 15 one-second runs per stock problem.
#include "ompl_planner.hpp"

#include <ompl/geometric/planners/rlrt/BiRLRT.h>
#include <ompl/geometric/planners/rlrt/RLRT.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/LBTRRT.h>
#include <ompl/geometric/planners/rrt/LazyRRT.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/geometric/planners/rrt/TRRT.h>

#include <ompl/base/goals/GoalState.h>
#include <ompl/base/goals/GoalStates.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mavplan::ompl_planners {
namespace {

// OMPL 1.5.2's ordered informed sampling (SORRT*, and RRT*/Informed RRT* with
// ordered_sampling and ordering_batch_size > 1) never returns, whatever the time limit, once
// the solution reaches the lower bound of any solution (the straight start-goal segment,
// common in free local space): OrderedInfSampler then loops forever looking for a sample that
// could still improve it. While solving, this raises the objective's cost threshold to just
// above that bound, so RRT*'s own "sufficiently short" check stops it first. A solution that
// close to the bound cannot be improved anyway, so nothing else changes.
template <class Base>
class StopAtOptimum : public Base {
 public:
  using Base::Base;

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override {
    this->checkValidity();  // runs setup(), which installs the objective (path length if none)
    const ompl::base::OptimizationObjectivePtr objective =
        this->pdef_ ? this->pdef_->getOptimizationObjective() : nullptr;
    const double bound = lowerBound(objective.get());
    if (!objective || !std::isfinite(bound)) return Base::solve(ptc);

    const ompl::base::Cost saved = objective->getCostThreshold();
    const ompl::base::Cost guard(bound + 1e-9 * std::max(1.0, std::abs(bound)));
    if (objective->isCostBetterThan(saved, guard)) objective->setCostThreshold(guard);
    struct Restore {
      ompl::base::OptimizationObjective& objective;
      ompl::base::Cost cost;
      ~Restore() { objective.setCostThreshold(cost); }
    } restore{*objective, saved};
    return Base::solve(ptc);
  }

 private:
  // The smallest heuristic start-goal cost: the informed set's minimal transverse diameter.
  // Only for goals given as states; other goal kinds are left unguarded (infinity).
  double lowerBound(const ompl::base::OptimizationObjective* objective) const {
    const ompl::base::ProblemDefinitionPtr& pdef = this->pdef_;
    if (!objective || !pdef) return std::numeric_limits<double>::infinity();
    std::vector<const ompl::base::State*> goals;
    const ompl::base::Goal* goal = pdef->getGoal().get();
    if (const auto* one = dynamic_cast<const ompl::base::GoalState*>(goal)) {
      goals.push_back(one->getState());
    } else if (const auto* many = dynamic_cast<const ompl::base::GoalStates*>(goal)) {
      for (std::size_t i = 0; i < many->getStateCount(); ++i) goals.push_back(many->getState(i));
    }
    double bound = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pdef->getStartStateCount(); ++i)
      for (const ompl::base::State* g : goals)
        bound = std::min(bound, objective->motionCostHeuristic(pdef->getStartState(i), g).value());
    return bound;
  }
};

}  // namespace

void addRrtPlanners(std::vector<PluginClass>& classes) {
  namespace og = ompl::geometric;
  classes.push_back(omplPlanner<StopAtOptimum<og::RRTstar>>(
      "ompl::geometric::RRTstar", "Asymptotically optimal RRT (Karaman & Frazzoli 2011)"));
  classes.push_back(omplPlanner<StopAtOptimum<og::InformedRRTstar>>(
      "ompl::geometric::InformedRRTstar",
      "RRT* sampling only the ellipsoid that can still improve the solution (Gammell et al. 2014)"));
  classes.push_back(omplPlanner<StopAtOptimum<og::SORRTstar>>(
      "ompl::geometric::SORRTstar",
      "Sorted informed RRT*: informed samples in batches, in cost order (Gammell et al. 2018)"));
  classes.push_back(omplPlanner<og::RRTsharp>(
      "ompl::geometric::RRTsharp",
      "RRT#: asymptotically optimal, keeps the tree consistent-optimal (Arslan & Tsiotras 2013)"));
  classes.push_back(omplPlanner<og::RRTXstatic>(
      "ompl::geometric::RRTXstatic",
      "Static RRTX: asymptotically optimal, rewires on epsilon improvements (Otte & Frazzoli 2015)"));
  classes.push_back(omplPlanner<og::RRT>(
      "ompl::geometric::RRT", "Rapidly-exploring random tree; first solution only (LaValle 1998)"));
  classes.push_back(omplPlanner<og::RRTConnect>(
      "ompl::geometric::RRTConnect",
      "Bidirectional RRT with greedy connection; first solution only (Kuffner & LaValle 2000)"));
  classes.push_back(
      omplPlanner<og::LazyRRT>("ompl::geometric::LazyRRT",
                               "RRT collision-checking edges only on a candidate path; first solution only"));
  classes.push_back(omplPlanner<og::TRRT>(
      "ompl::geometric::TRRT",
      "Transition-based RRT for state-cost maps; first solution only (Jaillet et al. 2010)"));
  classes.push_back(omplPlanner<og::BiTRRT>(
      "ompl::geometric::BiTRRT",
      "Bidirectional transition-based RRT; first solution only (Devaurs et al. 2013)"));
  classes.push_back(omplPlanner<og::LBTRRT>(
      "ompl::geometric::LBTRRT",
      "Lower-bound tree RRT, near-optimal within 1+epsilon (Salzman & Halperin 2014)"));
  classes.push_back(omplPlanner<og::RLRT>(
      "ompl::geometric::RLRT",
      "Range-limited random tree, heuristic-free baseline; first solution only (Luna et al. 2020)"));
  classes.push_back(omplPlanner<og::BiRLRT>(
      "ompl::geometric::BiRLRT",
      "Bidirectional range-limited random tree; first solution only (Luna et al. 2020)"));
}

}  // namespace mavplan::ompl_planners
