// kind: planning over the shared process pool (common/process_pool.hpp): every run is a child
// `mavplan bench-run` process. A fresh process per run is what makes a run's OMPL seed mean
// something (OMPL takes its seed once per process) and makes a crash, a memory cap or a hang
// cost only that run.
//
// Protocol: the child writes runs/<index>.json (via a temporary file and rename, so a record
// exists completely or not at all) and exits 0, or exits 3 after writing a record whose
// `failure` says why. Any other end (signal, other status, timeout) is recorded here as failed.
#include "../common/process_pool.hpp"
#include "planning.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mavplan::bench::planning {

namespace fs = std::filesystem;

namespace {

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

RunRecord failedRecord(const BenchSpec& spec, const RunSpec& run, const std::string& why, double wall_s) {
  const Experiment& e = spec.experiments[run.experiment];
  RunRecord r;
  r.index = run.index;
  r.experiment = e.name;
  r.problem = e.problems[run.problem].name;
  r.world = e.problems[run.problem].world;
  r.planner = e.planners[run.planner];
  r.run = run.run;
  r.seed = run.seed;
  r.failure = why;
  r.status = "Crash";
  r.time_s = wall_s;
  r.length_m = r.smoothed_length_m = r.path_cost = r.best_cost = std::nan("");
  r.min_clearance_m = r.mean_deviation_m = r.max_deviation_m = r.memory_mb = std::nan("");
  return r;
}

}  // namespace

std::vector<RunRecord> runPool(const BenchSpec& spec, const std::vector<RunSpec>& runs, const PoolOptions& o,
                               bool& interrupted) {
  const std::string runs_dir = o.out_dir + "/runs";
  fs::create_directories(runs_dir);
  const std::string exe = selfExe();
  auto base = [&](std::size_t i) { return runs_dir + "/" + std::to_string(runs[i].index); };
  std::vector<ProcessTask> tasks;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunSpec& run = runs[i];
    const Experiment& e = spec.experiments[run.experiment];
    ProcessTask t;
    t.argv = {exe,        "bench-run",       o.bench_file,    "--index",       std::to_string(run.index),
              "--result", base(i) + ".json", "--fingerprint", spec.fingerprint};
    if (o.overrides.runs > 0) t.argv.insert(t.argv.end(), {"--runs", std::to_string(o.overrides.runs)});
    if (o.overrides.seed) t.argv.insert(t.argv.end(), {"--seed", std::to_string(*o.overrides.seed)});
    t.log_path = base(i) + ".log";
    t.memory_limit_mb = e.memory_limit_mb;
    t.timeout_s = e.timeout_s;
    tasks.push_back(std::move(t));
  }

  std::vector<RunRecord> done;
  ProcessPoolHooks hooks;
  hooks.prepare = [&](std::size_t i) { fs::remove(base(i) + ".json"); };
  hooks.finished = [&](std::size_t i, const ProcessEnd& end, std::string&) {
    const std::string json = base(i) + ".json";
    RunRecord rec;
    if (end.exited() && (end.exitCode() == 0 || end.exitCode() == 3) && fs::exists(json)) {
      rec = recordFromJson(readFile(json), json);
    } else {
      rec = failedRecord(spec, runs[i], describeFailure(end, tasks[i]), end.wall_s);
      std::ofstream(json) << recordToJson(rec);  // so merge sees failed runs too
    }
    const bool ok = rec.failure.empty();
    done.push_back(std::move(rec));
    return ok;
  };
  // A complete record (written by rename) means the child is done and only exiting.
  hooks.has_result = [&](std::size_t i) { return fs::exists(base(i) + ".json"); };
  hooks.discard = [&](std::size_t i) { fs::remove(base(i) + ".json"); };
  ProcessPoolOptions po;
  po.jobs = o.jobs;
  po.quiet = o.quiet;
  interrupted = runProcessPool(tasks, hooks, po);
  std::sort(done.begin(), done.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.index < b.index; });
  return done;
}

}  // namespace mavplan::bench::planning
