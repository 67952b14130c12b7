#pragma once
// `mavplan bench BENCH.yaml --slurm N`: the sweep as a Slurm job array of N tasks (task i runs
// `--shard i/N` into DIR/shards/i) and a merge job that depends on it (`mavplan bench collect
// DIR`); `mavplan bench resubmit DIR` submits again only the shards that did not finish. The
// scripts, job ids and each task's exit status are kept in DIR/slurm/. See docs/cluster.md.
#include "../kind.hpp"

#include <string>

namespace mavplan::bench::slurm {

struct SubmitOptions {
  SweepOptions sweep;     // file, out, runs, seed (jobs and shard are set per task)
  int tasks = 0;          // N
  std::string partition;  // empty: the cluster's default
  std::string time;       // a Slurm time limit per task; empty: from the bench's timeout_s
  int cpus = 1;           // cores per task, also each task's --jobs
  std::string mem;        // a Slurm memory request per task; empty: from memory_limit_mb
  bool dry_run = false;   // write and print the scripts, submit nothing
};

// Checks everything before anything is submitted (the bench, N, sbatch on the PATH, a
// controller that answers, the partition): ConfigError naming what is wrong. Returns 0.
int submit(const SubmitOptions& options);

// The merge job's work: the shards whose task finished (exit status 0) merged into DIR, the
// others listed with the command that resubmits them. Returns 0 when every shard is in.
int collect(const std::string& dir);

// Submits again the array tasks of the shards that did not finish (planning shards --resume,
// keeping their finished runs) and a new merge job after them. Returns 0.
int resubmit(const std::string& dir, bool dry_run);

}  // namespace mavplan::bench::slurm
