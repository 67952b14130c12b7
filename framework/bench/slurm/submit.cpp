// `mavplan bench BENCH.yaml --slurm N`: checks, the two scripts, the submission.
#include "shell.hpp"
#include "slurm.hpp"
#include "submission.hpp"

#include <mavplan/errors.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace mavplan::bench::slurm {

namespace fs = std::filesystem;

namespace {

constexpr double kUnitMemoryMb = 1024.0;   // per unit running in parallel, when the bench sets none
constexpr double kParentMemoryMb = 512.0;  // the task's own `mavplan bench` process
constexpr double kSlackS = 300.0;          // start-up, loading, writing outputs

// D-HH:MM:SS, rounded up to the minute.
std::string slurmTime(double seconds) {
  const long minutes = static_cast<long>(std::ceil(seconds / 60.0));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld-%02ld:%02ld:00", minutes / 1440, minutes / 60 % 24, minutes % 60);
  return buf;
}

std::string selfExecutable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find this mavplan's own path (/proc/self/exe): " + ec.message());
  return p.string();
}

// Partitions the controller knows (sinfo), to refuse an unknown one before submitting.
std::vector<std::string> partitions() {
  const CommandResult r = runCommand({"sinfo", "-h", "-o", "%R"}, 30.0);
  std::vector<std::string> names;
  std::stringstream lines(r.output);
  for (std::string l; std::getline(lines, l);)
    if (!l.empty()) names.push_back(l);
  return names;
}

struct Resources {
  std::string time, mem;
};

Resources resourcesFor(const SubmitOptions& o, const SweepShape& shape) {
  Resources r;
  const std::size_t per_task = (shape.units + o.tasks - 1) / o.tasks;
  const std::size_t waves = (per_task + o.cpus - 1) / o.cpus;  // the task runs --jobs cpus units at a time
  r.time = o.time.empty() ? slurmTime(static_cast<double>(waves) * shape.unit_timeout_s + kSlackS) : o.time;
  const double unit_mb = shape.unit_memory_mb > 0 ? shape.unit_memory_mb : kUnitMemoryMb;
  r.mem = o.mem.empty()
              ? std::to_string(static_cast<long>(std::ceil(o.cpus * unit_mb + kParentMemoryMb))) + "M"
              : o.mem;
  return r;
}

std::string header(const std::string& job, const std::string& partition, const std::string& time,
                   const std::string& mem, int cpus, const std::string& log) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "#SBATCH --job-name=" << job << "\n"
    << "#SBATCH --cpus-per-task=" << cpus << "\n"
    << "#SBATCH --mem=" << mem << "\n"
    << "#SBATCH --time=" << time << "\n"
    << "#SBATCH --output=" << log << "\n";
  if (!partition.empty()) s << "#SBATCH --partition=" << partition << "\n";
  return s.str();
}

void writeScripts(const SubmitOptions& o, const Submission& s, const Resources& r,
                  const std::string& mavplan) {
  const std::string cwd = fs::current_path().string();
  std::ostringstream a;
  a << header("mavplan-" + s.name, o.partition, r.time, r.mem, o.cpus, s.slurmDir() + "/task-%a.log")
    << "#SBATCH --array=1-" << s.tasks << "\n"
    << "#SBATCH --chdir=" << shellQuote(cwd) << "\n"
    << "# Written by `" << o.sweep.command << "`.\n"
    << "# Task I runs shard I/" << s.tasks << " of " << s.units << " units into " << s.dir
    << "/shards/I; its exit status goes to slurm/status/I\n"
    << "# (`mavplan bench collect` merges the shards whose status is 0).\n"
    << "set -u\n"
    << "i=$SLURM_ARRAY_TASK_ID\n"
    << "mkdir -p " << shellQuote(s.slurmDir() + "/status") << "\n"
    << "rm -f " << shellQuote(s.slurmDir() + "/status/") << "$i\n"
    << shellQuote(mavplan) << " bench " << shellQuote(s.bench_file) << " --shard \"$i/" << s.tasks
    << "\" --out " << shellQuote(s.dir + "/shards/") << "\"$i\" --jobs " << o.cpus;
  if (o.sweep.runs > 0) a << " --runs " << o.sweep.runs;
  if (o.sweep.seed) a << " --seed " << *o.sweep.seed;
  if (s.resumable) a << " --resume";  // a resubmitted shard keeps the runs it finished
  a << "\nstatus=$?\n"
    << "echo \"$status\" > " << shellQuote(s.slurmDir() + "/status/") << "\"$i\"\n"
    << "exit \"$status\"\n";
  std::ostringstream m;
  m << header("mavplan-" + s.name + "-merge", o.partition, "0-02:00:00", "4096M", 1,
              s.slurmDir() + "/merge.log")
    << "#SBATCH --chdir=" << shellQuote(cwd) << "\n"
    << "# Runs after the array (afterany): merges the finished shards into " << s.dir << ",\n"
    << "# lists the others and the command that resubmits them.\n"
    << "exec " << shellQuote(mavplan) << " bench collect " << shellQuote(s.dir) << "\n";
  std::ofstream(s.arrayScript()) << a.str();
  std::ofstream(s.mergeScript()) << m.str();
}

}  // namespace

int submit(const SubmitOptions& o) {
  const std::string kind = benchFileKind(o.sweep.file);
  const SweepShape shape = findBenchKind(kind).shape(o.sweep);  // the bench file checked whole
  if (o.tasks < 1) throw ConfigError("--slurm " + std::to_string(o.tasks) + ": at least 1 task");
  if (static_cast<std::size_t>(o.tasks) > shape.units)
    throw ConfigError("--slurm " + std::to_string(o.tasks) + ": more tasks than the bench's " +
                      std::to_string(shape.units) + " units (runs, flights or mapping units)");
  if (o.cpus < 1) throw ConfigError("--cpus must be at least 1");
  if (!o.dry_run) {
    requireController();
    if (!o.partition.empty()) {
      const std::vector<std::string> known = partitions();
      if (std::find(known.begin(), known.end(), o.partition) == known.end()) {
        std::string list;
        for (const std::string& p : known) list += (list.empty() ? "" : ", ") + p;
        throw ConfigError("unknown partition '" + o.partition + "' (the cluster has: " + list + ")");
      }
    }
  }
  Submission s;
  s.dir = fs::absolute(o.sweep.out.empty() ? "runs/" + shape.name : o.sweep.out).lexically_normal().string();
  s.kind = kind;
  s.name = shape.name;
  s.bench_file = fs::absolute(o.sweep.file).lexically_normal().string();
  s.tasks = o.tasks;
  s.units = shape.units;
  s.resumable = shape.resumable;
  if (!o.dry_run && fs::exists(s.slurmDir() + "/submission.json"))
    throw ConfigError(s.dir + " already holds a Slurm submission: `mavplan bench collect " + s.dir +
                      "` or `mavplan bench resubmit " + s.dir + "`, or choose another --out");
  fs::create_directories(s.slurmDir() + "/status");
  fs::create_directories(s.dir + "/shards");
  const Resources r = resourcesFor(o, shape);
  writeScripts(o, s, r, selfExecutable());
  std::cerr << "mavplan bench: " << shape.units << " units of " << s.name << " (kind: " << kind << ") as "
            << s.tasks << " array tasks of " << o.cpus << " core" << (o.cpus > 1 ? "s" : "") << ", " << r.mem
            << ", " << r.time << " each\n";
  if (o.dry_run) {
    std::ifstream a(s.arrayScript()), m(s.mergeScript());
    std::cout << "# " << s.arrayScript() << "\n"
              << a.rdbuf() << "\n# " << s.mergeScript() << "\n"
              << m.rdbuf();
    std::cerr << "mavplan bench: --dry-run: nothing submitted; the scripts are in " << s.slurmDir() << "\n";
    return 0;
  }
  s.jobs.push_back(submitJobs(s, "1-" + std::to_string(s.tasks)));
  writeSubmission(s);
  const Submitted& b = s.jobs.back();
  std::cout << "submitted job array " << b.array_job << " (" << s.tasks << " tasks) and merge job "
            << b.merge_job << " (after it) -> " << s.dir << "\n"
            << "watch: squeue -j " << b.array_job << "," << b.merge_job << "    logs: " << s.slurmDir()
            << "/\n";
  return 0;
}

}  // namespace mavplan::bench::slurm
