#pragma once
// The one process pool of `mavplan bench` (every kind): each task is a child process (fork +
// exec), at most `jobs` at once, with progress on stderr, a wall timeout, an optional memory
// cap and Ctrl-C handling. What a task's child writes, and how its end becomes a result row,
// is the caller's (hooks below); the pool only launches, watches and reaps.
//
// Protocol with the hooks (all called on the calling thread, never concurrently):
//   prepare(i)            just before task i is launched: clear its old outputs
//   finished(i, end, note) task i's child ended (exit, signal, or killed at its timeout):
//                         record it; return false if it counts as failed; `note` (optional) is
//                         printed with the progress line
//   has_result(i)         after Ctrl-C, for each running task: true if its child already wrote
//                         its complete result (and is only exiting) -> waited for and finished()
//   discard(i)            after Ctrl-C, a task cut short: its partial outputs are removed (it is
//                         neither finished nor failed: it is simply not run)
// A child runs in its own process group, so a terminal's Ctrl-C reaches only this process.
#include <functional>
#include <string>
#include <vector>

namespace mavplan::bench {

struct ProcessTask {
  std::vector<std::string> argv;  // argv[0]: the executable
  std::string log_path;           // the child's stdout and stderr
  double memory_limit_mb = 0.0;   // RLIMIT_AS of the child; 0: none
  double timeout_s = 0.0;         // wall time before SIGKILL; 0: none
};

struct ProcessEnd {
  int status = 0;  // waitpid status
  bool timed_out = false;
  double wall_s = 0.0;
  bool exited() const;
  int exitCode() const;  // -1 unless exited()
};

struct ProcessPoolHooks {
  std::function<void(std::size_t)> prepare;
  std::function<bool(std::size_t, const ProcessEnd&, std::string& note)> finished;
  std::function<bool(std::size_t)> has_result;
  std::function<void(std::size_t)> discard;
};

struct ProcessPoolOptions {
  int jobs = 1;
  bool quiet = false;  // no progress
};

// Runs every task; returns true if it was interrupted by SIGINT or SIGTERM (no new task starts
// then, see the protocol above). Throws Error if fork fails.
bool runProcessPool(const std::vector<ProcessTask>& tasks, const ProcessPoolHooks& hooks,
                    const ProcessPoolOptions& options);

// Why a child that produced no result failed: "wall timeout: killed after 30 s (timeout_s)",
// "crashed: signal 6 (Aborted): <last log line>", "exited with status 2: <last log line>", and
// the memory cap when one was set.
std::string describeFailure(const ProcessEnd& end, const ProcessTask& task);

// The last non-blank line of a log (text after a progress line's last '\r'), at most 300 chars.
std::string lastLogLine(const std::string& path);

// This executable (/proc/self/exe), to launch children of the same build.
std::string selfExe();

}  // namespace mavplan::bench
