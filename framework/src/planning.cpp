#include <mavplan/planning.hpp>

#include <mavplan/config.hpp>
#include <mavplan/ompl_collision.hpp>
#include <mavplan/path_processing.hpp>
#include <mavplan/planner_report.hpp>

#include <ompl/base/Planner.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <sstream>

namespace mavplan {

namespace {

std::string text(const Vec3& p) {
  std::ostringstream out;
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return out.str();
}

void checkEndpoint(const PlanningProblem& problem, const Vec3& p, const char* what,
                   PlanningQueryError::Code out_of_bounds, PlanningQueryError::Code occupied) {
  const Aabb& b = problem.world.bounds;
  if (!p.allFinite())
    throw PlanningQueryError(PlanningQueryError::Code::InvalidQuery, std::string(what) + " is not finite");
  if (!b.contains(p))
    throw PlanningQueryError(out_of_bounds, std::string(what) + " " + text(p) +
                                                " is outside the world bounds " + text(b.min) + " - " +
                                                text(b.max) + " (" + problem.source + ")");
  if (!problem.world.obstacles->isFree(p, problem.robot)) {
    const auto hits = problem.world.obstacles->collidingObstacles(p, problem.robot);
    throw PlanningQueryError(occupied, std::string(what) + " " + text(p) +
                                           " is occupied: the robot there touches " + joinList(hits) + " (" +
                                           problem.source + ")");
  }
}

}  // namespace

void seedRandom(std::uint64_t seed) { ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed)); }

void validateQuery(const PlanningProblem& problem) {
  if (!problem.world.obstacles)
    throw PlanningQueryError(PlanningQueryError::Code::InvalidQuery, "problem has no world");
  checkEndpoint(problem, problem.start, "start", PlanningQueryError::Code::StartOutOfBounds,
                PlanningQueryError::Code::StartOccupied);
  checkEndpoint(problem, problem.goal, "goal", PlanningQueryError::Code::GoalOutOfBounds,
                PlanningQueryError::Code::GoalOccupied);
}

PlanningContext makePlanningContext(const PlanningProblem& problem) {
  PlanningContext context;
  context.obstacles = problem.world.obstacles;
  context.robot = problem.robot;
  context.bounds = problem.world.bounds;
  context.start = problem.start;
  context.goal = problem.goal;
  context.target_trajectory =
      problem.target_trajectory.empty() ? Path3{problem.start, problem.goal} : problem.target_trajectory;
  return context;
}

PlanResult plan(const PlannerRegistry& registry, const PlanningProblem& problem, const PlanRequest& request) {
  PlanResult result;
  result.planner_id = !request.planner_id.empty() ? request.planner_id
                      : problem.planner           ? *problem.planner
                                                  : registry.defaultPlannerId();
  const PlannerInstance& instance = registry.planner(result.planner_id);  // unknown id -> ConfigError
  result.planner_type = instance.type;
  if (!(request.time_limit_s > 0.0))
    throw PlanningQueryError(PlanningQueryError::Code::InvalidQuery, "time limit must be > 0 s");
  validateQuery(problem);

  result.seed = ompl::RNG::getSeed();

  auto si = makeSpaceInformation(problem.world.bounds, problem.world.obstacles, problem.robot);
  const PlanningContext context = makePlanningContext(problem);

  ConfiguredPlanner configured = registry.makePlanner(result.planner_id, si, context);
  result.sampler_id = configured.sampler_usage.sampler_id;

  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
  fromVec3(problem.start, start.get());
  fromVec3(problem.goal, goal.get());
  pdef->setStartAndGoalStates(start, goal);
  auto objective = std::make_shared<ompl::base::PathLengthOptimizationObjective>(si);
  if (instance.termination == Termination::FirstSolution)
    objective->setCostThreshold(objective->infiniteCost());  // any solution satisfies: stop at the first
  pdef->setOptimizationObjective(objective);

  ompl::base::Planner& planner = *configured.planner;
  planner.setProblemDefinition(pdef);
  planner.setup();

  ompl::base::PlannerTerminationCondition ptc =
      ompl::base::timedPlannerTerminationCondition(request.time_limit_s);
  if (instance.termination == Termination::FirstSolution)
    ptc = ompl::base::plannerOrTerminationCondition(ptc,
                                                    ompl::base::exactSolnPlannerTerminationCondition(pdef));

  const auto t0 = std::chrono::steady_clock::now();
  const ompl::base::PlannerStatus status = planner.solve(ptc);
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  result.status = status.asString();
  result.exact = status == ompl::base::PlannerStatus::EXACT_SOLUTION;
  result.solved = result.exact;
  if (auto* report = dynamic_cast<const PlannerReport*>(&planner); report && !result.solved)
    result.message = report->failureReason();
  if (pdef->hasSolution()) {
    auto path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    for (const ompl::base::State* s : path->getStates()) result.waypoints.push_back(toVec3(s));
    result.length_m = pathLength(result.waypoints);
    const SmoothingResult smoothed =
        smoothPath(result.waypoints, instance.smoothing, *problem.world.obstacles, problem.robot, si);
    result.metrics =
        computeMetrics(result.waypoints, smoothed, context.target_trajectory, *problem.world.obstacles,
                       problem.robot, 0.5 * problem.world.obstacles->resolution_m());
    result.smoothed_waypoints = smoothed.path;
  }
  if (configured.sampler_usage.samples) result.sampler_samples = *configured.sampler_usage.samples;
  return result;
}

}  // namespace mavplan
