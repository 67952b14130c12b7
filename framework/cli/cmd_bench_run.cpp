// One benchmark run, in its own process (`mavplan bench-run`), and its JSON record.
//
// Why not mavplan::plan(): the bench imposes the experiment's termination rule on every
// planner and records best cost over time. Cost over time comes from the ProblemDefinition's
// intermediate-solution callback, which the planner calls on its own thread at each
// improvement: exact improvement times, no sampling thread racing the planner (OMPL's
// Benchmark polls progress properties from a second thread), and deterministic content.
#include "cmd_bench.hpp"

#include <mavplan/ompl_collision.hpp>
#include <mavplan/path_processing.hpp>
#include <mavplan/planner_report.hpp>
#include <mavplan/planning.hpp>

#include <ompl/base/Planner.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace mavplan::cli::bench {

namespace {

double maxRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux: kilobytes
}

// JSON has no NaN/inf: they are written as null and read back as NaN.
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double num(const nlohmann::json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

// Start, goal and a path-length objective. FirstSolution: any solution satisfies the
// objective, so optimizing planners stop at it. TimeBudget: the default threshold (0 m) is
// never met, so every planner uses the budget.
std::shared_ptr<ompl::base::ProblemDefinition> makeProblemDefinition(
    const std::shared_ptr<ompl::base::SpaceInformation>& si, const PlanningProblem& problem, Rule rule) {
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si->getStateSpace()), goal(si->getStateSpace());
  fromVec3(problem.start, start.get());
  fromVec3(problem.goal, goal.get());
  pdef->setStartAndGoalStates(start, goal);
  auto objective = std::make_shared<ompl::base::PathLengthOptimizationObjective>(si);
  if (rule == Rule::FirstSolution) objective->setCostThreshold(objective->infiniteCost());
  pdef->setOptimizationObjective(objective);
  return pdef;
}

// Each run is a fresh process, so its first solve would pay for page faults, lazy
// initialisation in OMPL and FCL and cold caches (measured: A* 18x, RRTConnect 14x slower than
// in a warm process). A replanning vehicle runs its planner in a warm process, so the timed
// solve is preceded by one untimed solve of the same query by a separate planner instance
// (its own sampler counter; same SpaceInformation). It draws from the run's seeded random
// stream, so runs stay reproducible from their seed.
constexpr double kWarmUpLimitS = 0.5;

void warmUp(const PlannerRegistry& registry, const std::string& planner_id,
            const std::shared_ptr<ompl::base::SpaceInformation>& si, const PlanningContext& context,
            const PlanningProblem& problem, double limit_s) {
  ConfiguredPlanner warm = registry.makePlanner(planner_id, si, context);
  auto pdef = makeProblemDefinition(si, problem, Rule::FirstSolution);
  warm.planner->setProblemDefinition(pdef);
  warm.planner->setup();
  warm.planner->solve(
      ompl::base::plannerOrTerminationCondition(ompl::base::timedPlannerTerminationCondition(limit_s),
                                                ompl::base::exactSolnPlannerTerminationCondition(pdef)));
}

}  // namespace

RunRecord executeRun(const BenchSpec& spec, const RunSpec& run) {
  seedRandom(run.seed);  // before the registry: its planners own OMPL random generators
  const Experiment& exp = spec.experiments.at(run.experiment);
  const Problem& problem_ref = exp.problems.at(run.problem);
  RunRecord rec;
  rec.index = run.index;
  rec.experiment = exp.name;
  rec.problem = problem_ref.name;
  rec.world = problem_ref.world;
  rec.planner = exp.planners.at(run.planner);
  rec.run = run.run;
  rec.seed = run.seed;

  const PlannerRegistry registry = PlannerRegistry::fromFile(spec.planners_file);
  const PlanningProblem problem = problem_ref.load();
  validateQuery(problem);
  const PlannerInstance& instance = registry.planner(rec.planner);
  rec.planner_type = instance.type;

  auto si = makeSpaceInformation(problem.world.bounds, problem.world.obstacles, problem.robot);
  const PlanningContext context = makePlanningContext(problem);
  warmUp(registry, rec.planner, si, context, problem, std::min(exp.time_limit_s, kWarmUpLimitS));
  ConfiguredPlanner configured = registry.makePlanner(rec.planner, si, context);
  rec.sampler = configured.sampler_usage.sampler_id;

  auto pdef = makeProblemDefinition(si, problem, exp.rule);
  const ompl::base::OptimizationObjectivePtr objective = pdef->getOptimizationObjective();

  std::chrono::steady_clock::time_point t0;
  pdef->setIntermediateSolutionCallback([&rec, &t0](const ompl::base::Planner*,
                                                    const std::vector<const ompl::base::State*>&,
                                                    ompl::base::Cost c) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rec.progress.empty() || c.value() < rec.progress.back().second)
      rec.progress.emplace_back(t, c.value());
  });

  ompl::base::Planner& planner = *configured.planner;
  planner.setProblemDefinition(pdef);
  planner.setup();
  ompl::base::PlannerTerminationCondition ptc =
      ompl::base::timedPlannerTerminationCondition(exp.time_limit_s);
  if (exp.rule == Rule::FirstSolution)
    ptc = ompl::base::plannerOrTerminationCondition(ptc,
                                                    ompl::base::exactSolnPlannerTerminationCondition(pdef));

  t0 = std::chrono::steady_clock::now();
  const ompl::base::PlannerStatus status = planner.solve(ptc);
  rec.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rec.status = status.asString();
  rec.solved = status == ompl::base::PlannerStatus::EXACT_SOLUTION;
  rec.approximate = status == ompl::base::PlannerStatus::APPROXIMATE_SOLUTION;
  if (auto* report = dynamic_cast<const PlannerReport*>(&planner); report && !rec.solved)
    rec.message = report->failureReason();
  rec.best_cost = std::nan("");
  rec.length_m = rec.smoothed_length_m = rec.path_cost = std::nan("");
  rec.min_clearance_m = rec.mean_deviation_m = rec.max_deviation_m = std::nan("");
  if (pdef->hasSolution()) {
    auto path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    Path3 raw;
    for (const ompl::base::State* s : path->getStates()) raw.push_back(toVec3(s));
    rec.length_m = pathLength(raw);
    rec.best_cost = path->cost(objective).value();
    // Planners that report no intermediate solutions (RRTConnect, A*) get one point at the end.
    if (rec.progress.empty() || rec.best_cost < rec.progress.back().second)
      rec.progress.emplace_back(rec.time_s, rec.best_cost);
    const SmoothingResult smoothed =
        smoothPath(raw, instance.smoothing, *problem.world.obstacles, problem.robot, si);
    const PathMetrics m = computeMetrics(raw, smoothed, context.target_trajectory, *problem.world.obstacles,
                                         problem.robot, 0.5 * problem.world.obstacles->resolution_m());
    rec.smoothed_length_m = m.smoothed_length_m;
    rec.path_cost = m.path_cost;
    rec.min_clearance_m = m.min_clearance_m;
    rec.mean_deviation_m = m.mean_deviation_m;
    rec.max_deviation_m = m.max_deviation_m;
    rec.smoothing = m.smoothing;
  }
  if (configured.sampler_usage.samples) rec.sampler_samples = *configured.sampler_usage.samples;
  rec.memory_mb = maxRssMb();
  return rec;
}

std::string recordToJson(const RunRecord& r) {
  nlohmann::json j;
  j["index"] = r.index;
  j["experiment"] = r.experiment;
  j["problem"] = r.problem;
  j["world"] = r.world;
  j["planner"] = r.planner;
  j["planner_type"] = r.planner_type;
  j["run"] = r.run;
  j["seed"] = r.seed;
  j["failure"] = r.failure;
  j["solved"] = r.solved;
  j["approximate"] = r.approximate;
  j["status"] = r.status;
  j["message"] = r.message;
  j["time_s"] = num(r.time_s);
  j["memory_mb"] = num(r.memory_mb);
  j["length_m"] = num(r.length_m);
  j["smoothed_length_m"] = num(r.smoothed_length_m);
  j["path_cost"] = num(r.path_cost);
  j["min_clearance_m"] = num(r.min_clearance_m);
  j["mean_deviation_m"] = num(r.mean_deviation_m);
  j["max_deviation_m"] = num(r.max_deviation_m);
  j["best_cost"] = num(r.best_cost);
  j["smoothing"] = r.smoothing;
  j["sampler"] = r.sampler;
  j["sampler_samples"] = r.sampler_samples;
  nlohmann::json progress = nlohmann::json::array();
  for (const auto& [t, c] : r.progress) progress.push_back({num(t), num(c)});
  j["progress"] = progress;
  return j.dump();
}

RunRecord recordFromJson(const std::string& text, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    RunRecord r;
    r.index = j.at("index").get<std::size_t>();
    r.experiment = j.at("experiment").get<std::string>();
    r.problem = j.at("problem").get<std::string>();
    r.world = j.at("world").get<std::string>();
    r.planner = j.at("planner").get<std::string>();
    r.planner_type = j.at("planner_type").get<std::string>();
    r.run = j.at("run").get<int>();
    r.seed = j.at("seed").get<std::uint32_t>();
    r.failure = j.at("failure").get<std::string>();
    r.solved = j.at("solved").get<bool>();
    r.approximate = j.at("approximate").get<bool>();
    r.status = j.at("status").get<std::string>();
    r.message = j.at("message").get<std::string>();
    r.time_s = num(j.at("time_s"));
    r.memory_mb = num(j.at("memory_mb"));
    r.length_m = num(j.at("length_m"));
    r.smoothed_length_m = num(j.at("smoothed_length_m"));
    r.path_cost = num(j.at("path_cost"));
    r.min_clearance_m = num(j.at("min_clearance_m"));
    r.mean_deviation_m = num(j.at("mean_deviation_m"));
    r.max_deviation_m = num(j.at("max_deviation_m"));
    r.best_cost = num(j.at("best_cost"));
    r.smoothing = j.at("smoothing").get<std::string>();
    r.sampler = j.at("sampler").get<std::string>();
    r.sampler_samples = j.at("sampler_samples").get<std::uint64_t>();
    for (const auto& p : j.at("progress")) r.progress.emplace_back(num(p.at(0)), num(p.at(1)));
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not a bench run record: " + e.what());
  }
}

void writeRecords(const std::string& dir, const std::vector<RunRecord>& records) {
  const std::string tmp = dir + "/runs.jsonl.tmp";
  {
    std::ofstream out(tmp);
    for (const auto& r : records) out << recordToJson(r) << "\n";
    if (!out) throw Error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, dir + "/runs.jsonl");
}

std::vector<RunRecord> readRecords(const std::string& dir) {
  std::map<std::size_t, RunRecord> by_index;
  std::ifstream jsonl(dir + "/runs.jsonl");
  int line_no = 0;
  for (std::string line; std::getline(jsonl, line);) {
    ++line_no;
    if (line.empty()) continue;
    RunRecord r = recordFromJson(line, dir + "/runs.jsonl:" + std::to_string(line_no));
    by_index[r.index] = std::move(r);
  }
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/runs", ec)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    RunRecord r = recordFromJson(text.str(), entry.path().string());
    by_index[r.index] = std::move(r);
  }
  std::vector<RunRecord> out;
  for (auto& [i, r] : by_index) out.push_back(std::move(r));
  return out;
}

}  // namespace mavplan::cli::bench
