#pragma once
// kind: planning (the bench library's, framework/bench/README.md). Data flow:
//   bench YAML --loadBenchSpec--> BenchSpec --makeRunList--> RunSpec[] (index, seed)
//   each RunSpec runs in its own `mavplan bench-run` process --> RunRecord (runs/<index>.json,
//   gathered into runs.jsonl when the sweep ends)
//   RunRecord[] + Manifest --writeOutputs--> results.csv, summary.md, ompl/*.log, plots/*.svg
// The per-run JSON records are the single source of truth: interrupting, sharding and
// `bench merge` all just regenerate the outputs from whatever records exist.
#include <mavplan/planner_options.hpp>  // Termination
#include <mavplan/stats.hpp>
#include <mavplan/world_loader.hpp>

#include "../common/common.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mavplan::bench::planning {

// How every run of an experiment stops (overrides the registry instance's `termination`),
// in the bench file's words: first_solution (the first exact solution, or the time cap) or
// time_budget (always the full budget, recording best cost over time).
const char* ruleName(Termination rule);

// One world x one query: what a run plans on.
struct Problem {
  std::string name;                       // unique within its experiment
  std::string world;                      // world name (several queries share one)
  std::string source;                     // file or generator description, for the logs
  std::function<PlanningProblem()> load;  // rebuilds the problem (the child process calls it)
};

struct Experiment {
  std::string name;
  std::vector<std::string> planners;  // registry ids
  std::string reference;
  std::vector<Problem> problems;
  int runs = 10;
  Termination rule = Termination::FirstSolution;
  double time_limit_s = 1.0;     // cap (FirstSolution) or budget (TimeBudget)
  double memory_limit_mb = 0.0;  // RLIMIT_AS of each run's process; 0 = none
  double timeout_s = 0.0;        // wall time of one run's process before it is killed
};

struct BenchSpec {
  std::string file;  // absolute
  std::string name;
  std::string kind;  // planning | mapping | mission
  std::string planners_file;
  std::uint64_t seed = 1;
  std::vector<Experiment> experiments;
  std::string fingerprint;  // hash of the file's text + overrides: shards must agree on it
};

struct Overrides {
  int runs = 0;  // 0: the file's
  std::optional<std::uint64_t> seed;
};

// Parses and validates a planning bench file: every planner id, world file and query is
// checked here (loading every world), so bad input fails before any run starts.
BenchSpec loadBenchSpec(const std::string& path, const Overrides& overrides, bool validate_worlds = true);

struct RunSpec {
  std::size_t index = 0;  // position in the full run list
  int experiment = 0, problem = 0, planner = 0, run = 0;
  std::uint32_t seed = 1;  // OMPL seed of the run's process: f(bench seed, index)
};

// Order: experiment, run, problem, planner (so a partial sweep covers every planner evenly).
std::vector<RunSpec> makeRunList(const BenchSpec& spec);
std::uint32_t runSeed(std::uint64_t bench_seed, std::size_t index);
// Shard i of n (1-based): the runs with index % n == i - 1.
std::vector<RunSpec> shardOf(const std::vector<RunSpec>& runs, int shard_index, int shard_count);

struct RunRecord {
  std::size_t index = 0;
  std::string experiment, problem, world, planner, planner_type;
  int run = 0;
  std::uint32_t seed = 0;
  std::string failure;  // empty: the run's process finished; else why it did not (crash, cap, timeout)
  bool solved = false, approximate = false;
  std::string status;  // OMPL PlannerStatus text, "Crash" for failed runs
  std::string message;
  double time_s = 0.0;  // inside Planner::solve
  double memory_mb = 0.0;
  double length_m = 0.0, smoothed_length_m = 0.0, path_cost = 0.0;
  double min_clearance_m = 0.0, mean_deviation_m = 0.0, max_deviation_m = 0.0;
  double best_cost = 0.0;  // objective cost of the final solution (path length)
  std::string smoothing, sampler;
  std::uint64_t sampler_samples = 0;
  std::vector<std::pair<double, double>> progress;  // (time s, best cost) at each improvement
};

std::string recordToJson(const RunRecord& record);  // one line
RunRecord recordFromJson(const std::string& text, const std::string& where);
// A sweep's records: <dir>/runs.jsonl (one per line, by index) once the sweep ended, and
// <dir>/runs/<index>.json while it runs. readRecords reads both (merged by index).
void writeRecords(const std::string& dir, const std::vector<RunRecord>& records);
std::vector<RunRecord> readRecords(const std::string& dir);

// Runs one run in this process (seedRandom first: call before anything creates an OMPL RNG).
RunRecord executeRun(const BenchSpec& spec, const RunSpec& run);

// Everything the outputs need besides the records; written as manifest.json so `merge` needs
// no bench file.
struct ExperimentInfo {
  std::string name;
  std::vector<std::string> planners;
  std::vector<std::string> planner_types;
  std::vector<std::string> planner_settings;  // "key = value" lines for the OMPL log
  std::string reference;
  std::vector<std::string> problems, problem_sources;
  int runs = 0;
  std::string rule;
  double time_limit_s = 0.0, memory_limit_mb = 0.0;
};

struct Manifest : ManifestHeader {  // kind "planning"
  std::uint64_t seed = 1;
  std::size_t total_runs = 0;
  std::vector<ExperimentInfo> experiments;
};

Manifest makeManifest(const BenchSpec& spec);
std::string manifestToJson(const Manifest& manifest);
Manifest manifestFromJson(const std::string& text, const std::string& where);

// results.csv, summary.md, ompl/<experiment>__<problem>.log, plots/*.svg. `records` sorted by index.
void writeOutputs(const std::string& dir, const Manifest& manifest, const std::vector<RunRecord>& records,
                  bool complete);
void writeCsv(const std::string& path, const std::vector<RunRecord>& records);
void writeSummary(const std::string& path, const Manifest& manifest, const std::vector<RunRecord>& records,
                  bool complete);
// One OMPL benchmark log per (experiment, problem); returns the files written.
std::vector<std::string> writeOmplLogs(const std::string& dir, const Manifest& manifest,
                                       const std::vector<RunRecord>& records);
std::vector<std::string> writePlots(const std::string& dir, const Manifest& manifest,
                                    const std::vector<RunRecord>& records);

struct PoolOptions {
  int jobs = 1;
  std::string out_dir;
  std::string bench_file;
  Overrides overrides;
  bool quiet = false;
};
// Runs `runs` in child processes, at most `jobs` at once; returns the finished runs' records
// (failed ones included) sorted by index. Stops launching on SIGINT; `interrupted` is set then.
std::vector<RunRecord> runPool(const BenchSpec& spec, const std::vector<RunSpec>& runs,
                               const PoolOptions& options, bool& interrupted);

}  // namespace mavplan::bench::planning
