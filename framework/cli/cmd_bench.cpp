// `mavplan bench BENCH.yaml [--slurm N]`, `mavplan bench merge DIR... --out DIR`,
// `mavplan bench collect|resubmit DIR` (Slurm) and the hidden per-unit `mavplan bench-run`:
// options only. The work is the bench library's (framework/bench/): the
// file's `kind` picks a BenchKind (planning, mapping, mission), which loads, runs, merges and
// writes.
#include "commands.hpp"
#include "validators.hpp"

#include <mavplan/errors.hpp>

#include "kind.hpp"
#include "slurm/slurm.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mavplan::cli {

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
  bool jobs_given = false;
  // --slurm
  int slurm_tasks = 0;
  std::string partition, time, mem;
  int cpus = 1;
  bool dry_run = false;
  std::string slurm_dir;  // collect / resubmit
  // merge
  std::vector<std::string> merge_dirs;
  // bench-run
  std::size_t index = 0;
  std::string result;
  std::string fingerprint;  // the parent's: a bench file edited mid-sweep fails the run
};

// The directories' manifests say which kind of sweep each holds; all must be the same kind.
int mergeShards(const BenchOptions& o, const std::string& command) {
  if (o.merge_dirs.empty()) throw ConfigError("bench merge: give the shard directories");
  if (o.out.empty()) throw ConfigError("bench merge: --out DIR is required");
  std::string kind;
  for (const std::string& dir : o.merge_dirs) {
    const std::string k = bench::manifestKind(dir);
    if (!kind.empty() && k != kind)
      throw ConfigError(dir + "/manifest.json: a kind: " + k + " sweep, but " + o.merge_dirs.front() +
                        " is kind: " + kind);
    kind = k;
  }
  return bench::findBenchKind(kind).merge(o.merge_dirs, o.out, command);
}

}  // namespace

void addBenchCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench",
      "Comparative runs from a bench YAML (kind: planning | mapping | mission); see docs/bench/README.md");
  cmd->add_option("bench", o->file, "Bench YAML");
  cmd->add_option("--out", o->out, "Output directory (default runs/<name>)");
  cmd->add_option("--runs", o->runs, "Override every experiment's runs (planning only)")->check(kPositive);
  auto* seed =
      cmd->add_option("--seed", o->seed, "Bench seed (default: the file's); run seeds derive from it")
          ->check(kUnsigned);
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
  auto* slurm =
      cmd->add_option("--slurm", o->slurm_tasks,
                      "Submit the sweep to Slurm as a job array of N tasks (task i: --shard i/N) and a "
                      "merge job after it (docs/cluster.md)")
          ->check(CLI::Range(1, 1000000));
  cmd->add_option("--partition", o->partition, "--slurm: the partition (default: the cluster's)");
  cmd->add_option("--time", o->time,
                  "--slurm: time limit per task, Slurm's format (default: from timeout_s)");
  cmd->add_option("--cpus", o->cpus, "--slurm: cores per task, also each task's --jobs (default 1)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--mem", o->mem,
                  "--slurm: memory per task, Slurm's format (default: from memory_limit_mb)");
  cmd->add_flag("--dry-run", o->dry_run, "--slurm: write and print the scripts, submit nothing");
  CLI::App* collect = cmd->add_subcommand(
      "collect", "Merge the finished shards of a --slurm submission into its directory; list the missing");
  collect->add_option("dir", o->slurm_dir, "The submission's --out")->required();
  CLI::App* resubmit = cmd->add_subcommand(
      "resubmit", "Submit again only the shards of a --slurm submission that did not finish");
  resubmit->add_option("dir", o->slurm_dir, "The submission's --out")->required();
  resubmit->add_flag("--dry-run", o->dry_run, "Say what would be submitted");
  CLI::App* merge = cmd->add_subcommand(
      "merge", "Combine shard output directories (planning, mission or mapping) into one");
  merge->add_option("dirs", o->merge_dirs, "Shard output directories")->required();
  merge->add_option("--out", o->out, "Output directory")->required();
  auto* jobs = cmd->get_option("--jobs");
  cmd->callback([o, seed, merge, collect, resubmit, slurm, jobs, &action] {
    o->seed_given = seed->count() > 0;
    o->jobs_given = jobs->count() > 0;
    if (collect->parsed()) {
      action = [o] { return bench::slurm::collect(o->slurm_dir); };
      return;
    }
    if (resubmit->parsed()) {
      action = [o] { return bench::slurm::resubmit(o->slurm_dir, o->dry_run); };
      return;
    }
    if (merge->parsed()) {
      std::string command = "mavplan bench merge";
      for (const auto& d : o->merge_dirs) command += " " + d;
      command += " --out " + o->out;
      action = [o, command] { return mergeShards(*o, command); };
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
    if (slurm->count() > 0) {
      if (o->jobs_given || !o->shard.empty() || o->resume)
        throw CLI::ValidationError(
            "--slurm",
            "sets each task's --shard and --jobs (--cpus); resubmit with `mavplan bench "
            "resubmit DIR`, not --resume");
      command += " --slurm " + std::to_string(o->slurm_tasks);
      action = [o, command] {
        bench::slurm::SubmitOptions s;
        s.sweep.file = o->file;
        s.sweep.out = o->out;
        s.sweep.command = command;
        s.sweep.runs = o->runs;
        if (o->seed_given) s.sweep.seed = o->seed;
        s.tasks = o->slurm_tasks;
        s.partition = o->partition;
        s.time = o->time;
        s.cpus = o->cpus;
        s.mem = o->mem;
        s.dry_run = o->dry_run;
        return bench::slurm::submit(s);
      };
      return;
    }
    if (!o->partition.empty() || !o->time.empty() || !o->mem.empty() || o->cpus != 1 || o->dry_run)
      throw CLI::ValidationError("--partition/--time/--cpus/--mem/--dry-run", "only with --slurm N");
    action = [o, command] {
      bench::SweepOptions s;
      s.file = o->file;
      s.out = o->out;
      s.command = command;
      s.jobs = o->jobs;
      s.shard = o->shard;
      s.runs = o->runs;
      if (o->seed_given) s.seed = o->seed;
      s.resume = o->resume;
      return bench::findBenchKind(bench::benchFileKind(o->file)).sweep(s);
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
    action = [o] {
      bench::ChildOptions c;
      c.file = o->file;
      c.result = o->result;
      c.fingerprint = o->fingerprint;
      c.index = o->index;
      c.runs = o->runs;
      if (o->seed_given) c.seed = o->seed;
      return bench::findBenchKind(bench::benchFileKind(o->file)).child(c);
    };
  });
}

}  // namespace mavplan::cli
