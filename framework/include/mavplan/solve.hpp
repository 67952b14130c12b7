#pragma once
// One way to run a configured planner on one query: problem definition and objective,
// termination condition, Planner::solve, the raw path, smoothing and metrics. plan(), the
// executive's replanner, the bench's runs and the registry's sampler probe all call solve().
#include <mavplan/path_metrics.hpp>
#include <mavplan/planner_options.hpp>  // Termination
#include <mavplan/planning_context.hpp>
#include <mavplan/smoothing.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace mavplan {

struct ConfiguredPlanner;

struct SolveRequest {
  Termination termination = Termination::FirstSolution;
  double time_limit_s = 1.0;
  // > 0: the solve stops after this many checks of its termination condition instead of at
  // time_limit_s (one per planner iteration for OMPL's planners): the same answer on any machine.
  long max_iterations = 0;
  // Also stops the solve when it returns true (polled by the planner between iterations).
  std::function<bool()> stop_when;
  // Called on the planner's own thread at each improved solution: seconds since the solve
  // began and the solution's cost (path length). Exact times, no polling thread.
  std::function<void(double time_s, double cost)> on_improvement;
  // Smooth the raw path with the planner instance's method (`smooth:`; none without an
  // instance). Approximate paths too unless smooth_approximate is false: reports show them, a
  // vehicle never flies one and should not wait for it to be smoothed.
  bool smooth = true;
  bool smooth_approximate = true;
  bool metrics = false;  // PathMetrics of the smoothed path (needs smooth)
};

struct SolveResult {
  std::string status;  // OMPL's PlannerStatus text
  bool exact = false;  // EXACT_SOLUTION: the goal is reached
  bool approximate = false;
  double time_s = 0.0;  // wall time inside Planner::solve
  Path3 path;           // the raw path, exact or approximate; empty when there is none
  double length_m = std::numeric_limits<double>::quiet_NaN();
  double cost = std::numeric_limits<double>::quiet_NaN();  // the objective's cost of `path`
  std::optional<SmoothingResult> smoothed;
  std::optional<PathMetrics> metrics;
  std::string message;                // the planner's own explanation of a failure (PlannerReport)
  std::uint64_t sampler_samples = 0;  // draws from the configured sampler (0 without one)
};

// Solves start -> goal of `problem` with `planner` (on the SpaceInformation it was made for).
// A planner may be solved once: make a new ConfiguredPlanner for the next query.
SolveResult solve(ConfiguredPlanner& planner, const PlanningContext& problem, const SolveRequest& request);

}  // namespace mavplan
