#include <mavplan/planning.hpp>

#include <mavplan/deadline.hpp>

#include <mavplan/config.hpp>
#include <mavplan/ompl_collision.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/solve.hpp>
#include <mavplan/world.hpp>

#include <ompl/util/RandomNumbers.h>

#include <cstdio>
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

  // A planner that ignores its termination condition is abandoned at its hard deadline
  // (deadline.hpp); what its thread uses is shared with it, except the registry, which must
  // outlive it (the CLI ends the process with std::_Exit then).
  struct Work {
    ConfiguredPlanner configured;
    PlanningContext context;
    SolveRequest request;
  };
  auto work = std::make_shared<Work>(Work{std::move(configured), context, SolveRequest{}});
  work->request.termination = instance.termination;
  work->request.time_limit_s = request.time_limit_s;
  work->request.metrics = true;
  const double deadline_s = plannerHardDeadlineS(request.time_limit_s);
  const std::optional<SolveResult> done = callWithDeadline<SolveResult>(
      [work] { return solve(work->configured, work->context, work->request); }, deadline_s);
  if (!done) {
    char why[200];
    std::snprintf(why, sizeof why,
                  "planner %s did not return within its hard deadline (%.2f s for a %.3f s time limit): it "
                  "ignores its termination condition, or the query is too large for it",
                  result.planner_id.c_str(), deadline_s, request.time_limit_s);
    throw Error(why);
  }
  const SolveResult& solved = *done;
  result.time_s = solved.time_s;
  result.status = solved.status;
  result.exact = result.solved = solved.exact;
  result.message = solved.message;
  result.sampler_samples = solved.sampler_samples;
  if (!solved.path.empty()) {
    result.waypoints = solved.path;
    result.length_m = solved.length_m;
    result.metrics = *solved.metrics;
    result.smoothed_waypoints = solved.smoothed->path;
  }
  return result;
}

}  // namespace mavplan
