// `mavplan bench BENCH.yaml`: comparative runs, dispatched on the file's `kind`:
//   planning (default)  this file and cmd_bench_*.cpp
//   mapping             runMappingSweep (cmd_bench_mapping.hpp, units of bench_mapping.hpp),
//                       when the build defines MAVPLAN_HAVE_MAPPING_BENCH (framework/CMakeLists.txt)
//   mission             runMissionBench (cmd_bench_mission.hpp, flights as `mavplan fly`
//                       children), when the build defines MAVPLAN_HAVE_MISSION_BENCH
// Every kind runs its work in child processes on the one pool of cmd_bench_pool.hpp.
// plus `mavplan bench merge DIR... --out DIR` and the hidden per-run `mavplan bench-run`.
#include "cmd_bench.hpp"

#include "commands.hpp"

#include <mavplan/config.hpp>

#include <ompl/util/Console.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <new>
#include <sstream>

#ifdef MAVPLAN_HAVE_MAPPING_BENCH
#include "cmd_bench_mapping.hpp"  // run x scan source units over bench_mapping.hpp
#endif
#ifdef MAVPLAN_HAVE_MISSION_BENCH
#include "cmd_bench_mission.hpp"  // missions x seeds x planners/maps over runMission()
#endif

namespace mavplan::cli {

namespace fs = std::filesystem;
using namespace bench;

namespace {

struct BenchOptions {
  std::string file;
  std::string out;
  int runs = 0;
  std::uint64_t seed = 1;
  bool seed_given = false;
  int jobs = 1;
  bool resume = false;
  std::string shard;  // "I/N"
  // merge
  std::vector<std::string> merge_dirs;
  // bench-run
  std::size_t index = 0;
  std::string result;
  std::string fingerprint;  // the parent's: a bench file edited mid-sweep fails the run
};

// Other kinds: the engineers owning them provide these entry points (see the top comment).
int runOtherKind(const std::string& kind, const BenchOptions& o, const std::string& command) {
#ifdef MAVPLAN_HAVE_MAPPING_BENCH
  if (kind == "mapping") {
    if (o.resume || o.runs > 0 || o.seed_given)
      throw ConfigError("kind: mapping takes --out, --jobs and --shard (runs are in " + o.file + ")");
    MappingSweepOptions mo;
    mo.jobs = o.jobs;
    mo.shard = o.shard;
    return runMappingSweep(o.file, o.out, command, mo);
  }
#endif
#ifdef MAVPLAN_HAVE_MISSION_BENCH
  if (kind == "mission") {
    if (o.resume || o.runs > 0 || o.seed_given)
      throw ConfigError("kind: mission takes --out, --jobs and --shard (seeds are in " + o.file + ")");
    MissionBenchOptions mo;
    mo.jobs = o.jobs;
    mo.shard = o.shard;
    return runMissionBench(o.file, o.out, command, mo);
  }
#endif
  (void)o;
  (void)command;
  throw ConfigError(o.file + ": kind '" + kind + "' is not available in this build (only kind: planning is)");
}

std::size_t spec_index(const Manifest& m, const std::string& experiment) {
  for (std::size_t i = 0; i < m.experiments.size(); ++i)
    if (m.experiments[i].name == experiment) return i;
  throw Error("run record of unknown experiment '" + experiment + "'");
}

int runPlanning(const BenchOptions& o, const std::string& command) {
  Overrides ov;
  ov.runs = o.runs;
  if (o.seed_given) ov.seed = o.seed;
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const BenchSpec spec = loadBenchSpec(o.file, ov);  // every planner, world and query checked here
  int shard_index = 1, shard_count = 1;
  if (!o.shard.empty()) bench::parseShard(o.shard, shard_index, shard_count);
  const std::vector<RunSpec> all = makeRunList(spec);
  std::vector<RunSpec> runs = shardOf(all, shard_index, shard_count);

  const std::string out = o.out.empty() ? "runs/" + spec.name : o.out;
  fs::create_directories(out);
  std::vector<RunRecord> kept;  // --resume: finished runs of the same sweep in `out`
  if (o.resume && fs::exists(out + "/manifest.json")) {
    const Manifest old = manifestFromJson(bench::readText(out + "/manifest.json"), out + "/manifest.json");
    if (old.fingerprint != spec.fingerprint || old.shard_index != shard_index ||
        old.shard_count != shard_count)
      throw ConfigError(
          "--resume: " + out +
          " holds a different sweep (bench file, --runs, --seed or --shard changed); use another --out");
    std::map<std::size_t, bool> wanted;
    for (const auto& r : runs) wanted[r.index] = true;
    for (RunRecord& r : readRecords(out))
      if (wanted.count(r.index) && r.failure.empty()) kept.push_back(std::move(r));  // failed runs: again
    std::map<std::size_t, bool> have;
    for (const auto& r : kept) have[r.index] = true;
    runs.erase(
        std::remove_if(runs.begin(), runs.end(), [&](const RunSpec& r) { return have.count(r.index) > 0; }),
        runs.end());
    std::cerr << "mavplan bench: resuming: " << kept.size() << " finished runs kept\n";
  } else {
    fs::remove_all(out + "/runs");  // records of an earlier sweep must not mix with these
    fs::remove(out + "/runs.jsonl");
  }
  Manifest manifest = makeManifest(spec);
  manifest.command = command;
  manifest.shard_index = shard_index;
  manifest.shard_count = shard_count;
  std::ofstream(out + "/manifest.json") << manifestToJson(manifest) << "\n";

  std::cerr << "mavplan bench: " << runs.size() << " runs"
            << (shard_count > 1 ? " (shard " + o.shard + " of " + std::to_string(all.size()) + ")" : "")
            << ", " << o.jobs << " job" << (o.jobs > 1 ? "s" : "") << " -> " << out << "\n";
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  if (o.jobs > cores)
    std::cerr << "mavplan bench: warning: --jobs " << o.jobs << " > " << cores
              << " cores: runs compete for cores, so times are inflated (use --jobs <= cores for timing)\n";
  PoolOptions pool;
  pool.jobs = o.jobs;
  pool.out_dir = out;
  pool.bench_file = spec.file;
  pool.overrides = ov;
  bool interrupted = false;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RunRecord> records = runPool(spec, runs, pool, interrupted);
  for (auto& r : records)  // a process that died before loading the registry could not say
    if (r.planner_type.empty()) {
      const ExperimentInfo& e = manifest.experiments[spec_index(manifest, r.experiment)];
      const auto it = std::find(e.planners.begin(), e.planners.end(), r.planner);
      if (it != e.planners.end()) r.planner_type = e.planner_types[it - e.planners.begin()];
    }
  manifest.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!kept.empty()) {
    records.insert(records.end(), kept.begin(), kept.end());
    std::sort(records.begin(), records.end(),
              [](const RunRecord& a, const RunRecord& b) { return a.index < b.index; });
  }
  writeRecords(out, records);
  fs::remove_all(out + "/runs");  // gathered into runs.jsonl (with the children's logs: reasons are in it)
  writeOutputs(out, manifest, records, records.size() == manifest.total_runs);
  std::size_t failed = 0;
  for (const auto& r : records) failed += !r.failure.empty();
  std::cout << "wrote " << out << "/{summary.md,results.csv,ompl/,plots/} (" << records.size() << " runs"
            << (failed ? ", " + std::to_string(failed) + " failed" : "")
            << (interrupted ? ", interrupted" : "") << ")\n";
  return interrupted ? 130 : 0;
}

// Combines shard directories: records are unioned by run index (the same index must be the
// same run: seed, planner and problem are checked), manifests must agree on the fingerprint.
int runMerge(const BenchOptions& o, const std::string& command) {
  if (o.merge_dirs.empty()) throw ConfigError("bench merge: give the shard directories");
  if (o.out.empty()) throw ConfigError("bench merge: --out DIR is required");
  // The manifests say which kind of sweep each directory holds (planning manifests predate
  // the `kind` field: none means planning). All must be the same kind.
  std::string kind;
  for (const std::string& dir : o.merge_dirs) {
    const std::string mpath = dir + "/manifest.json";
    std::string k;
    try {
      k = nlohmann::json::parse(bench::readText(mpath)).value("kind", std::string("planning"));
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(mpath + ": not a bench manifest: " + e.what());
    }
    if (!kind.empty() && k != kind)
      throw ConfigError(mpath + ": a kind: " + k + " sweep, but " + o.merge_dirs.front() +
                        " is kind: " + kind);
    kind = k;
  }
#ifdef MAVPLAN_HAVE_MISSION_BENCH
  if (kind == "mission") return runMissionMerge(o.merge_dirs, o.out, command);
#endif
#ifdef MAVPLAN_HAVE_MAPPING_BENCH
  if (kind == "mapping") return runMappingMerge(o.merge_dirs, o.out, command);
#endif
  if (kind != "planning")
    throw ConfigError("bench merge: kind '" + kind + "' is not available in this build");
  std::optional<Manifest> merged;
  std::map<std::size_t, RunRecord> records;
  double wall = 0;
  for (const std::string& dir : o.merge_dirs) {
    const std::string mpath = dir + "/manifest.json";
    const Manifest m = manifestFromJson(bench::readText(mpath), mpath);
    if (!merged) {
      merged = m;
    } else if (m.fingerprint != merged->fingerprint || m.seed != merged->seed) {
      throw ConfigError(mpath + ": not a shard of the same sweep (bench file, --runs or --seed differ from " +
                        o.merge_dirs.front() + ")");
    }
    merged->started_at = std::min(merged->started_at, m.started_at);
    wall += m.wall_s;
    for (RunRecord& r : readRecords(dir)) {
      auto [it, inserted] = records.emplace(r.index, r);
      if (!inserted &&
          (it->second.seed != r.seed || it->second.planner != r.planner || it->second.problem != r.problem))
        throw ConfigError(dir + ": run " + std::to_string(r.index) +
                          " differs from the same run in another shard");
    }
  }
  merged->shard_index = merged->shard_count = 1;
  merged->wall_s = wall;
  merged->command = command;
  std::vector<RunRecord> list;
  for (auto& [i, r] : records) list.push_back(r);
  fs::create_directories(o.out);
  writeRecords(o.out, list);
  const bool complete = list.size() == merged->total_runs;
  writeOutputs(o.out, *merged, list, complete);
  std::cout << "merged " << list.size() << " of " << merged->total_runs << " runs from "
            << o.merge_dirs.size() << " directories into " << o.out << (complete ? "" : " (incomplete)")
            << "\n";
  return complete ? 0 : 1;
}

// The hidden child: one run, its record written atomically. Exit 0 done, 3 failed (record says why).
int runOne(const BenchOptions& o) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
#ifdef MAVPLAN_HAVE_MAPPING_BENCH
  if (benchKind(o.file) == "mapping") return runMappingChild(o.file, o.index, o.result, o.fingerprint);
#endif
  Overrides ov;
  ov.runs = o.runs;
  if (o.seed_given) ov.seed = o.seed;
  const BenchSpec spec = loadBenchSpec(o.file, ov, /*validate_worlds=*/false);
  const std::vector<RunSpec> runs = makeRunList(spec);
  if (o.index >= runs.size())
    throw ConfigError("bench-run: index " + std::to_string(o.index) + " out of range");
  if (!o.fingerprint.empty() && o.fingerprint != spec.fingerprint)
    throw ConfigError(o.file +
                      " or its planners file changed since the sweep started (this run would not match "
                      "the others)");
  const RunSpec& run = runs[o.index];
  RunRecord rec;
  int status = 0;
  try {
    rec = executeRun(spec, run);
  } catch (const std::bad_alloc&) {
    rec = RunRecord{};
    rec.failure =
        "out of memory (memory cap " + fmt(spec.experiments[run.experiment].memory_limit_mb, 0) + " MB)";
    status = 3;
  } catch (const std::exception& e) {
    rec = RunRecord{};
    rec.failure = std::string("error: ") + e.what();
    status = 3;
  }
  if (status != 0) {
    const Experiment& e = spec.experiments[run.experiment];
    rec.index = run.index;
    rec.experiment = e.name;
    rec.problem = e.problems[run.problem].name;
    rec.world = e.problems[run.problem].world;
    rec.planner = e.planners[run.planner];
    rec.run = run.run;
    rec.seed = run.seed;
    rec.status = "Crash";
    rec.length_m = rec.smoothed_length_m = rec.path_cost = rec.best_cost = std::nan("");
    rec.min_clearance_m = rec.mean_deviation_m = rec.max_deviation_m = rec.memory_mb = std::nan("");
  }
  const std::string tmp = o.result + ".tmp";
  {
    std::ofstream out(tmp);
    out << recordToJson(rec);
    if (!out) throw Error("cannot write " + tmp);
  }
  fs::rename(tmp, o.result);
  return status;
}

}  // namespace

void addBenchCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Comparative runs from a bench YAML (kind: planning | mapping | mission); see docs/bench/README.md");
  cmd->add_option("bench", o->file, "Bench YAML");
  cmd->add_option("--out", o->out, "Output directory (default runs/<name>)");
  cmd->add_option("--runs", o->runs, "Override every experiment's runs (planning only)")
      ->check(CLI::PositiveNumber);
  auto* seed =
      cmd->add_option("--seed", o->seed, "Bench seed (default: the file's); run seeds derive from it");
  cmd->add_option(
         "--jobs", o->jobs,
         "Runs (planning), flights (mission) or units (mapping) in parallel processes (timing: --jobs 1 on a "
         "shared machine, at most one per core)")
      ->check(CLI::Range(1, 256));
  cmd->add_option(
      "--shard", o->shard,
      "Run only slice I of N of the run list (I/N, 1-based; any kind); combine with `bench merge`");
  cmd->add_flag(
      "--resume", o->resume,
      "Keep the finished runs already in --out (same bench file, seed, runs, shard) and run the rest");
  CLI::App* merge = cmd->add_subcommand(
      "merge", "Combine shard output directories (planning, mission or mapping) into one");
  merge->add_option("dirs", o->merge_dirs, "Shard output directories")->required();
  merge->add_option("--out", o->out, "Output directory")->required();
  cmd->callback([o, seed, merge, &action] {
    o->seed_given = seed->count() > 0;
    if (merge->parsed()) {
      std::string command = "mavplan bench merge";
      for (const auto& d : o->merge_dirs) command += " " + d;
      command += " --out " + o->out;
      action = [o, command] { return runMerge(*o, command); };
      return;
    }
    if (o->file.empty()) throw CLI::RequiredError("bench: the bench YAML");
    std::string command = "mavplan bench " + o->file;
    if (!o->out.empty()) command += " --out " + o->out;
    if (o->runs > 0) command += " --runs " + std::to_string(o->runs);
    if (o->seed_given) command += " --seed " + std::to_string(o->seed);
    if (o->jobs != 1) command += " --jobs " + std::to_string(o->jobs);
    if (!o->shard.empty()) command += " --shard " + o->shard;
    if (o->resume) command += " --resume";
    action = [o, command] {
      const std::string kind = benchKind(o->file);
      return kind == "planning" ? runPlanning(*o, command) : runOtherKind(kind, *o, command);
    };
  });

  CLI::App* one = app.add_subcommand("bench-run", "");  // internal: one run of a sweep
  one->group("");                                       // hidden from --help
  one->add_option("bench", o->file)->required();
  one->add_option("--index", o->index)->required();
  one->add_option("--result", o->result)->required();
  one->add_option("--runs", o->runs);
  one->add_option("--fingerprint", o->fingerprint);
  auto* one_seed = one->add_option("--seed", o->seed);
  one->callback([o, one_seed, &action] {
    o->seed_given = one_seed->count() > 0;
    action = [o] { return runOne(*o); };
  });
}

}  // namespace mavplan::cli
