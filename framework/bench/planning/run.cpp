// One benchmark run, in its own process (`mavplan bench-run`), and its JSON record.
//
// Why not mavplan::plan(): the bench imposes the experiment's termination rule on every
// planner, warms the process up and records best cost over time (solve()'s on_improvement:
// the planner's own intermediate-solution callback, so exact improvement times and
// deterministic content, not OMPL Benchmark's polling thread).
#include "planning.hpp"

#include <mavplan/ompl_collision.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/solve.hpp>

#include <mavplan/json_number.hpp>

#include <nlohmann/json.hpp>

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace mavplan::bench::planning {

namespace {

double maxRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux: kilobytes
}

// Each run is a fresh process, so its first solve would pay for page faults, lazy
// initialisation in OMPL and FCL and cold caches (measured: A* 18x, RRTConnect 14x slower than
// in a warm process). A replanning vehicle runs its planner in a warm process, so the timed
// solve is preceded by one untimed solve of the same query by a separate planner instance
// (its own sampler counter; same SpaceInformation). It draws from the run's seeded random
// stream, so runs stay reproducible from their seed.
constexpr double kWarmUpLimitS = 0.5;

// What the warm-up faulted in must stay for the timed solve, as in a process that keeps
// planning: by default glibc gives the top of the heap back to the kernel when the warm-up's
// planner is destroyed (above 128 KB free) and serves large blocks by fresh mmaps, so the timed
// solve faulted the same pages in again. On a VM a fault costs microseconds (8 µs per 4 KB page
// measured on the bench machine, 2026-12-22): A* in a fresh process ran 3.5x its warm time.
void keepHeapPages() {
  mallopt(M_TRIM_THRESHOLD, 1 << 30);   // never trim the heap's top
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // blocks up to 32 MB (glibc's maximum) from the heap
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
  rec.planner_type = registry.planner(rec.planner).type;

  keepHeapPages();
  auto si = makeSpaceInformation(problem.world.bounds, problem.world.obstacles, problem.robot);
  const PlanningContext context = makePlanningContext(problem);
  {
    ConfiguredPlanner warm = registry.makePlanner(rec.planner, si, context);
    SolveRequest warm_up;
    warm_up.time_limit_s = std::min(exp.time_limit_s, kWarmUpLimitS);
    warm_up.smooth = false;
    solve(warm, context, warm_up);
  }
  ConfiguredPlanner configured = registry.makePlanner(rec.planner, si, context);
  rec.sampler = configured.sampler_usage.sampler_id;

  SolveRequest request;
  request.termination = exp.rule;
  request.time_limit_s = exp.time_limit_s;
  request.metrics = true;
  request.on_improvement = [&rec](double t, double cost) {
    if (rec.progress.empty() || cost < rec.progress.back().second) rec.progress.emplace_back(t, cost);
  };
  const SolveResult solved = solve(configured, context, request);
  rec.time_s = solved.time_s;
  rec.status = solved.status;
  rec.solved = solved.exact;
  rec.approximate = solved.approximate;
  rec.message = solved.message;
  rec.best_cost = solved.cost;
  rec.length_m = solved.length_m;
  rec.smoothed_length_m = rec.path_cost = std::nan("");
  rec.min_clearance_m = rec.mean_deviation_m = rec.max_deviation_m = std::nan("");
  if (solved.metrics) {
    // Planners that report no intermediate solutions (RRTConnect, A*) get one point at the end.
    if (rec.progress.empty() || rec.best_cost < rec.progress.back().second)
      rec.progress.emplace_back(rec.time_s, rec.best_cost);
    const PathMetrics& m = *solved.metrics;
    rec.smoothed_length_m = m.smoothed_length_m;
    rec.path_cost = m.path_cost;
    rec.min_clearance_m = m.min_clearance_m;
    rec.mean_deviation_m = m.mean_deviation_m;
    rec.max_deviation_m = m.max_deviation_m;
    rec.smoothing = m.smoothing;
  }
  rec.sampler_samples = solved.sampler_samples;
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
  j["time_s"] = jsonNumber(r.time_s);
  j["memory_mb"] = jsonNumber(r.memory_mb);
  j["length_m"] = jsonNumber(r.length_m);
  j["smoothed_length_m"] = jsonNumber(r.smoothed_length_m);
  j["path_cost"] = jsonNumber(r.path_cost);
  j["min_clearance_m"] = jsonNumber(r.min_clearance_m);
  j["mean_deviation_m"] = jsonNumber(r.mean_deviation_m);
  j["max_deviation_m"] = jsonNumber(r.max_deviation_m);
  j["best_cost"] = jsonNumber(r.best_cost);
  j["smoothing"] = r.smoothing;
  j["sampler"] = r.sampler;
  j["sampler_samples"] = r.sampler_samples;
  nlohmann::json progress = nlohmann::json::array();
  for (const auto& [t, c] : r.progress) progress.push_back({jsonNumber(t), jsonNumber(c)});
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
    r.time_s = numberFromJson(j.at("time_s"));
    r.memory_mb = numberFromJson(j.at("memory_mb"));
    r.length_m = numberFromJson(j.at("length_m"));
    r.smoothed_length_m = numberFromJson(j.at("smoothed_length_m"));
    r.path_cost = numberFromJson(j.at("path_cost"));
    r.min_clearance_m = numberFromJson(j.at("min_clearance_m"));
    r.mean_deviation_m = numberFromJson(j.at("mean_deviation_m"));
    r.max_deviation_m = numberFromJson(j.at("max_deviation_m"));
    r.best_cost = numberFromJson(j.at("best_cost"));
    r.smoothing = j.at("smoothing").get<std::string>();
    r.sampler = j.at("sampler").get<std::string>();
    r.sampler_samples = j.at("sampler_samples").get<std::uint64_t>();
    for (const auto& p : j.at("progress"))
      r.progress.emplace_back(numberFromJson(p.at(0)), numberFromJson(p.at(1)));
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

}  // namespace mavplan::bench::planning
