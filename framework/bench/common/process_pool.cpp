// The process pool shared by every `mavplan bench` kind (protocol: common/process_pool.hpp).
#include "process_pool.hpp"

#include "common.hpp"  // fmt

#include <mavplan/errors.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

namespace mavplan::bench {

namespace fs = std::filesystem;
using SteadyClock = std::chrono::steady_clock;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
// Internal linkage (not extern "C"): cmd_fly.cpp has its own handler in the same executable.
void onBenchInterrupt(int) { g_interrupted = 1; }

pid_t launch(const ProcessTask& task) {
  std::vector<char*> argv;
  for (const auto& a : task.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;  // parent (or -1)
  // Child: only async-signal-safe calls until exec. Its own process group, so a terminal's
  // Ctrl-C reaches only the parent, which then decides what to do with unfinished tasks.
  setpgid(0, 0);
  if (task.memory_limit_mb > 0) {
    rlimit lim{};
    lim.rlim_cur = lim.rlim_max = static_cast<rlim_t>(task.memory_limit_mb * 1024.0 * 1024.0);
    setrlimit(RLIMIT_AS, &lim);
  }
  const int fd = open(task.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  execv(task.argv[0].c_str(), argv.data());
  _exit(127);
}

double secondsSince(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

}  // namespace

bool ProcessEnd::exited() const { return WIFEXITED(status); }
int ProcessEnd::exitCode() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

std::string lastLogLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \r\t") != std::string::npos) last = line;
  const auto cr = last.find_last_of('\r');  // progress lines: keep the text after the last \r
  if (cr != std::string::npos) last = last.substr(cr + 1);
  return last.size() > 300 ? last.substr(0, 300) + "..." : last;
}

std::string selfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("mavplan") : p.string();
}

std::string describeFailure(const ProcessEnd& end, const ProcessTask& task) {
  if (end.timed_out) return "wall timeout: killed after " + fmt(task.timeout_s, 1) + " s (timeout_s)";
  std::string why;
  if (WIFSIGNALED(end.status)) {
    const int sig = WTERMSIG(end.status);
    const char* d = strsignal(sig);
    why = "crashed: signal " + std::to_string(sig) + (d ? std::string(" (") + d + ")" : "");
  } else {
    why = "exited with status " + std::to_string(end.exitCode());
  }
  const std::string tail = lastLogLine(task.log_path);
  if (!tail.empty()) why += ": " + tail;
  if (task.memory_limit_mb > 0)
    why += " (memory cap " + fmt(task.memory_limit_mb, 0) + " MB may have been hit)";
  return why;
}

bool runProcessPool(const std::vector<ProcessTask>& tasks, const ProcessPoolHooks& hooks,
                    const ProcessPoolOptions& o) {
  struct sigaction sa {};
  sa.sa_handler = onBenchInterrupt;  // no SA_RESTART: the sleep below returns early
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  g_interrupted = 0;

  struct Active {
    pid_t pid = -1;
    std::size_t task = 0;
    SteadyClock::time_point started;
    bool timed_out = false;
  };
  std::vector<Active> active;
  std::size_t next = 0, done = 0, failed = 0;
  const auto t0 = SteadyClock::now();
  const bool tty = isatty(STDERR_FILENO);
  const std::size_t log_every = std::max<std::size_t>(1, tasks.size() / 100);  // non-tty: ~100 lines
  auto progress = [&](const std::string& note) {
    if (o.quiet) return;
    // A line with a note is a log line (kept); without one, a tty line is rewritten in place.
    if (!tty && note.empty() && done % log_every != 0 && done != tasks.size()) return;
    const double elapsed = secondsSince(t0);
    const double eta = done == 0 ? 0.0 : elapsed / done * (tasks.size() - done);
    std::cerr << (tty ? "\r" : "") << "[" << done << "/" << tasks.size() << "] " << fmt(elapsed, 0)
              << " s elapsed, ~" << fmt(eta, 0) << " s left"
              << (failed ? ", " + std::to_string(failed) + " failed" : "")
              << (note.empty() ? "" : "  (" + note + ")") << (tty && note.empty() ? "   " : "\n")
              << std::flush;
  };
  auto finish = [&](const Active& a, int status) {
    ProcessEnd end;
    end.status = status;
    end.timed_out = a.timed_out;
    end.wall_s = secondsSince(a.started);
    std::string note;
    const bool ok = hooks.finished(a.task, end, note);
    ++done;
    failed += !ok;
    progress(note);
  };

  while (!g_interrupted && (next < tasks.size() || !active.empty())) {
    while (!g_interrupted && next < tasks.size() && static_cast<int>(active.size()) < std::max(1, o.jobs)) {
      const std::size_t i = next++;
      if (hooks.prepare) hooks.prepare(i);
      const pid_t pid = launch(tasks[i]);
      if (pid < 0) throw Error(std::string("fork failed: ") + std::strerror(errno));
      active.push_back({pid, i, SteadyClock::now()});
    }
    bool reaped = false;
    for (auto it = active.begin(); it != active.end();) {
      int status = 0;
      if (waitpid(it->pid, &status, WNOHANG) == 0) {
        const double limit = tasks[it->task].timeout_s;
        if (!it->timed_out && limit > 0 && secondsSince(it->started) > limit) {
          kill(it->pid, SIGKILL);
          it->timed_out = true;
        }
        ++it;
        continue;
      }
      finish(*it, status);
      it = active.erase(it);
      reaped = true;
    }
    if (!reaped && !active.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const bool interrupted = g_interrupted != 0;
  // Interrupted: a child that already wrote its result is a finished task (keep it); the others
  // are stopped and discarded (not failures: they were cut short by the user).
  for (const Active& a : active) {
    int status = 0;
    const bool has_result = hooks.has_result && hooks.has_result(a.task);
    if (waitpid(a.pid, &status, has_result ? 0 : WNOHANG) == a.pid) {  // it ended meanwhile
      if (WIFEXITED(status))
        finish(a, status);
      else if (hooks.discard)
        hooks.discard(a.task);
      continue;
    }
    kill(a.pid, SIGKILL);
    waitpid(a.pid, &status, 0);
    if (hooks.discard) hooks.discard(a.task);
  }
  if (tty && !o.quiet) std::cerr << "\n";
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return interrupted;
}

}  // namespace mavplan::bench
