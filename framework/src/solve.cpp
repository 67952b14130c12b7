#include <mavplan/solve.hpp>

#include <mavplan/ompl_collision.hpp>
#include <mavplan/path_check.hpp>
#include <mavplan/planner_report.hpp>
#include <mavplan/registry.hpp>

#include <ompl/base/Planner.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <new>

namespace mavplan {

namespace ob = ompl::base;

namespace {

// Start, goal and a path-length objective. FirstSolution: any solution satisfies the
// objective, so optimizing planners stop at it. TimeLimit: the default threshold (0 m) is never
// met, so every planner uses the whole time.
std::shared_ptr<ob::ProblemDefinition> makeProblemDefinition(const ob::SpaceInformationPtr& si,
                                                             const PlanningContext& problem,
                                                             Termination termination) {
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
  fromVec3(problem.start, start.get());
  fromVec3(problem.goal, goal.get());
  pdef->setStartAndGoalStates(start, goal);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  if (termination == Termination::FirstSolution) objective->setCostThreshold(objective->infiniteCost());
  pdef->setOptimizationObjective(objective);
  return pdef;
}

ob::PlannerTerminationCondition makeTermination(const SolveRequest& request,
                                                const std::shared_ptr<ob::ProblemDefinition>& pdef) {
  ob::PlannerTerminationCondition ptc =
      request.max_iterations > 0
          ? ob::PlannerTerminationCondition([checks = std::make_shared<std::atomic<long>>(0),
                                             limit = request.max_iterations] { return ++*checks > limit; })
          : ob::timedPlannerTerminationCondition(request.time_limit_s);
  if (request.stop_when)
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition(request.stop_when));
  if (request.termination == Termination::FirstSolution)
    ptc = ob::plannerOrTerminationCondition(ptc, ob::exactSolnPlannerTerminationCondition(pdef));
  return ptc;
}

// The raw path, its cost, and what the request asks for of it.
void postProcess(const ob::ProblemDefinition& pdef, const ConfiguredPlanner& configured,
                 const PlanningContext& problem, const SolveRequest& request, SolveResult& result) {
  const ob::SpaceInformationPtr& si = configured.planner->getSpaceInformation();
  auto path = pdef.getSolutionPath()->as<ompl::geometric::PathGeometric>();
  for (const ob::State* s : path->getStates()) result.path.push_back(toVec3(s));
  result.length_m = pathLength(result.path);
  result.cost = path->cost(pdef.getOptimizationObjective()).value();
  if (!request.smooth || (!result.exact && !request.smooth_approximate)) return;
  const Smoothing method = configured.instance ? configured.instance->smoothing : Smoothing::None;
  result.smoothed = smoothPath(result.path, method, *problem.obstacles, problem.robot, si);
  if (request.metrics)
    result.metrics =
        computeMetrics(result.path, *result.smoothed, problem.target_trajectory, *problem.obstacles,
                       problem.robot, 0.5 * problem.obstacles->resolution_m());
}

// A planner plugin may return anything: its exact solution is flown (or counted) only if it is
// finite, inside the planning bounds, from the start to the goal and free for the body.
std::string solutionDefect(const ob::ProblemDefinition& pdef, const ob::SpaceInformationPtr& si,
                           const PlanningContext& problem) {
  Path3 path;
  for (const ob::State* s : pdef.getSolutionPath()->as<ompl::geometric::PathGeometric>()->getStates())
    path.push_back(toVec3(s));
  PathCheck check;
  check.map = problem.obstacles.get();
  check.body = problem.robot;
  check.start = problem.start;
  check.goal = problem.goal;
  if (const auto* region = dynamic_cast<const ob::GoalRegion*>(pdef.getGoal().get()))
    check.tolerance_m = std::max(check.tolerance_m, region->getThreshold());
  if (const auto* space = dynamic_cast<const ob::RealVectorStateSpace*>(si->getStateSpace().get())) {
    const ob::RealVectorBounds& b = space->getBounds();
    check.bounds = Aabb{Vec3(b.low[0], b.low[1], b.low[2]), Vec3(b.high[0], b.high[1], b.high[2])};
    check.bounds->min -= Vec3::Constant(1e-9);
    check.bounds->max += Vec3::Constant(1e-9);
  }
  return pathDefect(path, check);
}

}  // namespace

SolveResult solve(ConfiguredPlanner& configured, const PlanningContext& problem,
                  const SolveRequest& request) {
  ob::Planner& planner = *configured.planner;
  auto pdef = makeProblemDefinition(planner.getSpaceInformation(), problem, request.termination);

  using Clock = std::chrono::steady_clock;
  Clock::time_point t0;
  if (request.on_improvement)
    pdef->setIntermediateSolutionCallback(
        [&request, &t0](const ob::Planner*, const std::vector<const ob::State*>&, ob::Cost cost) {
          request.on_improvement(std::chrono::duration<double>(Clock::now() - t0).count(), cost.value());
        });
  planner.setProblemDefinition(pdef);
  planner.setup();
  const ob::PlannerTerminationCondition ptc = makeTermination(request, pdef);

  SolveResult result;
  t0 = Clock::now();
  ob::PlannerStatus status{ob::PlannerStatus::CRASH};
  try {
    status = planner.solve(ptc);
  } catch (const std::bad_alloc&) {
    throw;  // the process is out of memory (a bench run's cap): not the planner's answer
  } catch (const std::exception& e) {  // a plugin's failure, reported like any other
    result.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    result.status = "planner threw";
    result.message = std::string("solve() threw: ") + e.what();
    return result;
  } catch (...) {
    result.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    result.status = "planner threw";
    result.message = "solve() threw a non-standard exception";
    return result;
  }
  result.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  result.status = status.asString();
  result.exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  result.approximate = status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
  if (auto* report = dynamic_cast<const PlannerReport*>(&planner); report && !result.exact)
    result.message = report->failureReason();
  if (result.exact && !pdef->hasSolution()) {
    result.exact = false;
    result.status = "invalid solution";
    result.message = "the planner reported an exact solution but gave no path";
    return result;
  }
  if (result.exact) {
    if (const std::string defect = solutionDefect(*pdef, planner.getSpaceInformation(), problem);
        !defect.empty()) {
      result.exact = false;
      result.status = "invalid solution";
      result.message = "the planner's path " + defect;
      return result;
    }
  }
  if (pdef->hasSolution()) postProcess(*pdef, configured, problem, request, result);
  if (configured.sampler_usage.samples) result.sampler_samples = *configured.sampler_usage.samples;
  return result;
}

}  // namespace mavplan
