#pragma once
// One planning query, end to end: space, collision checking, configured planner, solve
// (solve.hpp). The problem is what a problem file describes (world_loader.hpp reads them).
#include <mavplan/geometry.hpp>
#include <mavplan/path_metrics.hpp>
#include <mavplan/planning_context.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace mavplan {

class FclWorld;
class PlannerRegistry;

struct LoadedWorld {
  Aabb bounds;
  std::shared_ptr<FclWorld> obstacles;
  std::string source;  // file it came from, or the problem file for inline worlds
};

struct PlanningProblem {
  std::string name;    // file stem
  std::string source;  // the problem file
  LoadedWorld world;
  RobotBody robot;
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  std::optional<std::string> planner;  // registry id
  Path3 target_trajectory;             // empty = straight line start -> goal
};

struct PlanRequest {
  std::string planner_id;  // empty: the problem's planner, else the registry default
  double time_limit_s = 1.0;
};

struct PlanResult {
  std::string planner_id;
  std::string planner_type;
  // `solved`: an exact solution (the goal is reached). `exact` mirrors OMPL's flag for the
  // returned path; when OMPL returns only an approximate path, solved = exact = false and
  // `waypoints` holds that approximate path.
  bool solved = false;
  bool exact = false;
  std::string status;   // OMPL's PlannerStatus text
  std::string message;  // the planner's own explanation of a failure (PlannerReport), if any
  double time_s = 0.0;  // wall time inside Planner::solve
  double length_m = 0.0;
  Path3 waypoints;
  // After smoothing (see smoothing.hpp); empty when there is no path.
  Path3 smoothed_waypoints;
  PathMetrics metrics;
  std::uint64_t seed = 0;  // OMPL's process-wide seed in effect
  std::string sampler_id;
  std::uint64_t sampler_samples = 0;  // samples drawn from the configured sampler
};

// Throws PlanningQueryError when the start or goal is out of bounds or occupied (naming the
// obstacle), ConfigError for an unknown planner id.
PlanResult plan(const PlannerRegistry& registry, const PlanningProblem& problem, const PlanRequest& request);

// Seeds OMPL's process-wide random generator. OMPL honours it only before its first random
// generator exists (planners own one from construction, so before loading a registry): call
// it first thing in main. Later queries in the same process continue the same stream.
void seedRandom(std::uint64_t seed);

// Checks start and goal without planning (same errors as plan()).
void validateQuery(const PlanningProblem& problem);

// What a planner plugin sees of `problem`; the target trajectory defaults to the straight line.
PlanningContext makePlanningContext(const PlanningProblem& problem);

}  // namespace mavplan
