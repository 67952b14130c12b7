// kind: planning as a BenchKind: the sweep (with --resume), merge and the per-run child.
#include "planning.hpp"

#include "../common/common.hpp"
#include "../kind.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>

#include <ompl/util/Console.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <new>
#include <optional>

namespace mavplan::bench {

namespace planning {

namespace fs = std::filesystem;

namespace {

std::size_t spec_index(const Manifest& m, const std::string& experiment) {
  for (std::size_t i = 0; i < m.experiments.size(); ++i)
    if (m.experiments[i].name == experiment) return i;
  throw Error("run record of unknown experiment '" + experiment + "'");
}

int runPlanning(const SweepOptions& o) {
  const std::string& command = o.command;
  Overrides ov;
  ov.runs = o.runs;
  ov.seed = o.seed;
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const BenchSpec spec = loadBenchSpec(o.file, ov);  // every planner, world and query checked here
  int shard_index = 1, shard_count = 1;
  if (!o.shard.empty()) parseShard(o.shard, shard_index, shard_count);
  const std::vector<RunSpec> all = makeRunList(spec);
  std::vector<RunSpec> runs = shardOf(all, shard_index, shard_count);

  const std::string out = o.out.empty() ? "runs/" + spec.name : o.out;
  fs::create_directories(out);
  std::vector<RunRecord> kept;  // --resume: finished runs of the same sweep in `out`
  if (o.resume && fs::exists(out + "/manifest.json")) {
    const Manifest old = manifestFromJson(readText(out + "/manifest.json"), out + "/manifest.json");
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
int runMerge(const std::vector<std::string>& dirs, const std::string& out, const std::string& command) {
  std::optional<Manifest> merged;
  std::map<std::size_t, RunRecord> records;
  double wall = 0;
  for (const std::string& dir : dirs) {
    const std::string mpath = dir + "/manifest.json";
    const Manifest m = manifestFromJson(readText(mpath), mpath);
    if (!merged) {
      merged = m;
    } else if (m.fingerprint != merged->fingerprint || m.seed != merged->seed) {
      throw ConfigError(mpath + ": not a shard of the same sweep (bench file, --runs or --seed differ from " +
                        dirs.front() + ")");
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
  fs::create_directories(out);
  writeRecords(out, list);
  const bool complete = list.size() == merged->total_runs;
  writeOutputs(out, *merged, list, complete);
  std::cout << "merged " << list.size() << " of " << merged->total_runs << " runs from " << dirs.size()
            << " directories into " << out << (complete ? "" : " (incomplete)") << "\n";
  return complete ? 0 : 1;
}

// The hidden child: one run, its record written atomically. Exit 0 done, 3 failed (record says why).
int runOne(const ChildOptions& o) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  Overrides ov;
  ov.runs = o.runs;
  ov.seed = o.seed;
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

}  // namespace planning

namespace {
class PlanningKind final : public BenchKind {
 public:
  SweepShape shape(const SweepOptions& o) const override {
    planning::Overrides ov;
    ov.runs = o.runs;
    ov.seed = o.seed;
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    const planning::BenchSpec spec = planning::loadBenchSpec(o.file, ov);
    SweepShape shape;
    shape.name = spec.name;
    shape.units = planning::makeRunList(spec).size();
    for (const auto& e : spec.experiments) {
      shape.unit_timeout_s = std::max(shape.unit_timeout_s, e.timeout_s);
      shape.unit_memory_mb = std::max(shape.unit_memory_mb, e.memory_limit_mb);
    }
    shape.resumable = true;
    return shape;
  }
  int sweep(const SweepOptions& options) const override { return planning::runPlanning(options); }
  int merge(const std::vector<std::string>& dirs, const std::string& out,
            const std::string& command) const override {
    return planning::runMerge(dirs, out, command);
  }
  int child(const ChildOptions& options) const override { return planning::runOne(options); }
};
}  // namespace

const BenchKind& planningKind() {
  static const PlanningKind kind;
  return kind;
}

}  // namespace mavplan::bench
