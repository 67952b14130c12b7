#pragma once
// Running Slurm's client programs from the bench: found on the PATH, with a deadline, output
// captured.
#include <string>
#include <vector>

namespace mavplan::bench::slurm {

struct CommandResult {
  int status = -1;     // exit status; 124 when the deadline passed; -1 when it could not run
  std::string output;  // stdout and stderr
};

// `program` found on the PATH, or empty.
std::string findOnPath(const std::string& program);
// Runs argv (argv[0] looked up on the PATH) with a deadline of `timeout_s` (coreutils timeout).
CommandResult runCommand(const std::vector<std::string>& argv, double timeout_s);
// A word for /bin/bash: single-quoted unless it is plainly safe.
std::string shellQuote(const std::string& word);

}  // namespace mavplan::bench::slurm
