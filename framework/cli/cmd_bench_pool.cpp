// The process pool: every run is a child `mavplan bench-run` process (fork + exec of this
// executable), at most `jobs` at once. A fresh process per run is what makes a run's OMPL seed
// mean something (OMPL takes its seed once per process) and makes a crash, a memory cap
// (RLIMIT_AS, set in the child before exec) or a hang cost only that run.
//
// Protocol: the child writes runs/<index>.json (via a temporary file and rename, so a record
// exists completely or not at all) and exits 0, or exits 3 after writing a record whose
// `failure` says why. Any other end (signal, other status, timeout) is recorded here as failed.
#include "cmd_bench.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace mavplan::cli::bench {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
// Internal linkage (not extern "C"): cmd_fly.cpp has its own handler in the same executable.
void onBenchInterrupt(int) { g_interrupted = 1; }

struct Active {
  pid_t pid = -1;
  RunSpec run;
  std::chrono::steady_clock::time_point started;
  bool timed_out = false;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string lastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.size() > 300 ? last.substr(0, 300) + "..." : last;
}

std::string selfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("mavplan") : p.string();
}

pid_t launch(const std::string& exe, const std::vector<std::string>& args, double memory_limit_mb,
             const std::string& log_path) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;  // parent (or -1)
  // Child: only async-signal-safe calls until exec. Its own process group, so a terminal's
  // Ctrl-C reaches only the parent, which then decides what to do with unfinished runs.
  setpgid(0, 0);
  if (memory_limit_mb > 0) {
    rlimit lim{};
    lim.rlim_cur = lim.rlim_max = static_cast<rlim_t>(memory_limit_mb * 1024.0 * 1024.0);
    setrlimit(RLIMIT_AS, &lim);
  }
  const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  execv(exe.c_str(), argv.data());
  _exit(127);
}

std::string signalName(int sig) {
  const char* d = strsignal(sig);
  return "signal " + std::to_string(sig) + (d ? std::string(" (") + d + ")" : "");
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
  struct sigaction sa {};
  sa.sa_handler = onBenchInterrupt;  // no SA_RESTART: the sleep below returns early
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  g_interrupted = 0;

  std::vector<RunRecord> done;
  std::vector<Active> active;
  std::size_t next = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = isatty(STDERR_FILENO);
  const std::size_t log_every = std::max<std::size_t>(1, runs.size() / 100);  // non-tty: ~100 lines
  auto progress = [&] {
    if (o.quiet) return;
    if (!tty && done.size() % log_every != 0 && done.size() != runs.size()) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = done.empty() ? 0.0 : elapsed / done.size() * (runs.size() - done.size());
    std::cerr << (tty ? "\r" : "") << "[" << done.size() << "/" << runs.size() << "] " << fmt(elapsed, 0)
              << " s elapsed, ~" << fmt(eta, 0) << " s left"
              << (failed ? ", " + std::to_string(failed) + " failed" : "") << (tty ? "   " : "\n")
              << std::flush;
  };

  // Records the end of a child: its own record, or a failure record saying why it has none.
  auto collect = [&](const Active& a, int status, double wall) {
    const Experiment& exp = spec.experiments[a.run.experiment];
    const std::string base = runs_dir + "/" + std::to_string(a.run.index);
    const bool exited = WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -1;
    RunRecord rec;
    if (exited && (code == 0 || code == 3) && fs::exists(base + ".json")) {
      rec = recordFromJson(readFile(base + ".json"), base + ".json");
    } else {
      std::string why;
      if (a.timed_out)
        why = "wall timeout: killed after " + fmt(exp.timeout_s, 1) + " s (timeout_s)";
      else if (WIFSIGNALED(status))
        why = "crashed: " + signalName(WTERMSIG(status));
      else
        why = "exited with status " + std::to_string(code);
      const std::string tail = lastLine(base + ".log");
      if (!tail.empty() && !a.timed_out) why += ": " + tail;
      if (exp.memory_limit_mb > 0 && !a.timed_out)
        why += " (memory cap " + fmt(exp.memory_limit_mb, 0) + " MB may have been hit)";
      rec = failedRecord(spec, a.run, why, wall);
      std::ofstream(base + ".json") << recordToJson(rec);  // so merge sees failed runs too
    }
    if (!rec.failure.empty()) ++failed;
    done.push_back(std::move(rec));
    progress();
  };

  while (!g_interrupted && (next < runs.size() || !active.empty())) {
    while (!g_interrupted && next < runs.size() && static_cast<int>(active.size()) < std::max(1, o.jobs)) {
      const RunSpec& run = runs[next++];
      const std::string base = runs_dir + "/" + std::to_string(run.index);
      std::vector<std::string> args = {
          exe, "bench-run", o.bench_file, "--index", std::to_string(run.index), "--result", base + ".json"};
      args.insert(args.end(), {"--fingerprint", spec.fingerprint});
      if (o.overrides.runs > 0) args.insert(args.end(), {"--runs", std::to_string(o.overrides.runs)});
      if (o.overrides.seed) args.insert(args.end(), {"--seed", std::to_string(*o.overrides.seed)});
      fs::remove(base + ".json");
      const double mem = spec.experiments[run.experiment].memory_limit_mb;
      const pid_t pid = launch(exe, args, mem, base + ".log");
      if (pid < 0) throw Error(std::string("fork failed: ") + std::strerror(errno));
      active.push_back({pid, run, std::chrono::steady_clock::now()});
    }
    bool reaped = false;
    for (auto it = active.begin(); it != active.end();) {
      int status = 0;
      const pid_t r = waitpid(it->pid, &status, WNOHANG);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
      const Experiment& exp = spec.experiments[it->run.experiment];
      if (r == 0) {
        if (!it->timed_out && wall > exp.timeout_s) {
          kill(it->pid, SIGKILL);
          it->timed_out = true;
        }
        ++it;
        continue;
      }
      collect(*it, status, wall);
      it = active.erase(it);
      reaped = true;
    }
    if (!reaped && !active.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  interrupted = g_interrupted != 0;
  // Interrupted: a child that already exited with its record is a finished run (keep it);
  // the others are stopped and discarded (not failures: they were cut short by the user).
  for (auto& a : active) {
    int status = 0;
    // A complete record (written by rename) means the child is done and only exiting.
    const bool has_record = fs::exists(runs_dir + "/" + std::to_string(a.run.index) + ".json");
    if (waitpid(a.pid, &status, has_record ? 0 : WNOHANG) == a.pid && WIFEXITED(status)) {
      collect(a, status, std::chrono::duration<double>(std::chrono::steady_clock::now() - a.started).count());
      continue;
    }
    kill(a.pid, SIGKILL);
    waitpid(a.pid, &status, 0);
    fs::remove(runs_dir + "/" + std::to_string(a.run.index) + ".json");
  }
  if (tty && !o.quiet) std::cerr << "\n";
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  std::sort(done.begin(), done.end(),
            [](const RunRecord& a, const RunRecord& b) { return a.index < b.index; });
  return done;
}

}  // namespace mavplan::cli::bench
