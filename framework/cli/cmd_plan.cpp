// `mavplan plan`: one planning query from a problem file.
#include "commands.hpp"
#include "json_output.hpp"
#include "validators.hpp"

#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/util/Console.h>

#include <iomanip>
#include <iostream>
#include <memory>
#include <random>

namespace mavplan::cli {

namespace {

struct PlanOptions {
  std::string problem;
  std::string planner;
  std::string planners_file;
  double time_limit_s = 1.0;
  std::uint64_t seed = 0;
  bool seed_given = false;
  bool json = false;
  bool verbose = false;
};

void printHuman(const PlanResult& r, const PlanningProblem& problem) {
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "problem  " << problem.name << " (" << problem.source << ")\n";
  std::cout << "planner  " << r.planner_id << " (" << r.planner_type << ")";
  if (!r.sampler_id.empty())
    std::cout << ", sampler " << r.sampler_id << " (" << r.sampler_samples << " samples)";
  std::cout << "\n";
  std::cout << "result   " << (r.solved ? "solved" : "NOT solved") << " (" << r.status << ") in "
            << r.time_s * 1e3 << " ms\n";
  if (!r.message.empty()) std::cout << "reason   " << r.message << "\n";
  if (!r.waypoints.empty())
    std::cout << "path     " << r.waypoints.size() << " waypoints, " << r.length_m << " m"
              << (r.exact ? "" : " (approximate: does not reach the goal)") << "\n";
  if (!r.smoothed_waypoints.empty())
    std::cout << "smoothed " << r.metrics.smoothing << ": " << r.metrics.smoothed_length_m
              << " m, min clearance " << r.metrics.min_clearance_m << " m, path cost " << r.metrics.path_cost
              << ", deviation mean " << r.metrics.mean_deviation_m << " m / max " << r.metrics.max_deviation_m
              << " m\n";
  std::cout << "seed     " << r.seed << "\n";
}

int run(const PlanOptions& o) {
  // Before anything creates an OMPL random generator (planners own one), or the seed is ignored.
  const std::uint64_t seed = o.seed_given ? o.seed : std::random_device{}();
  seedRandom(seed);
  // OMPL warns on every BIT* setup that it renamed itself; errors still show.
  ompl::msg::setLogLevel(o.verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_ERROR);

  const std::string planners_file =
      o.planners_file.empty() ? PlannerRegistry::defaultFile() : o.planners_file;
  try {
    const PlannerRegistry registry = PlannerRegistry::fromFile(planners_file);
    const PlanningProblem problem = loadProblem(o.problem);
    PlanRequest request;
    request.planner_id = o.planner;
    request.time_limit_s = o.time_limit_s;
    const PlanResult result = plan(registry, problem, request);
    if (o.json)
      std::cout << planResultJson(result, problem) << "\n";
    else
      printHuman(result, problem);
    return result.solved ? 0 : 1;
  } catch (const PlanningQueryError& e) {
    if (o.json) std::cout << errorJson("invalid_query", e.what()) << "\n";
    std::cerr << "mavplan: error: " << e.what() << "\n";
    return 2;
  } catch (const Error& e) {
    if (o.json) std::cout << errorJson("bad_input", e.what()) << "\n";
    std::cerr << "mavplan: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void addPlanCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Solve one planning query from a problem file");
  cmd->add_option("problem", o->problem, "Problem YAML (world, robot, start, goal, ...)")->required();
  cmd->add_option("--planner", o->planner,
                  "Planner id from the registry (default: the problem's, else the registry's)");
  cmd->add_option("--planners", o->planners_file, "Planner registry YAML (default: config/planners.yaml)");
  cmd->add_option("--time-limit", o->time_limit_s, "Planning time limit in seconds")
      ->check(kPositive)
      ->capture_default_str();
  auto* seed =
      cmd->add_option("--seed", o->seed, "OMPL random seed (default: random, printed)")->check(kUnsigned);
  cmd->add_flag("--json", o->json, "Print one JSON object instead of the summary");
  cmd->add_flag("--verbose", o->verbose, "Show OMPL's informational messages");
  cmd->callback([o, seed, &action] {
    o->seed_given = seed->count() > 0;
    action = [o] { return run(*o); };
  });
}

}  // namespace mavplan::cli
