#pragma once
// What `--slurm` leaves in DIR/slurm/ and reads back: submission.json (the sweep, N, the
// scripts' paths and every submitted job id), array.sbatch, merge.sbatch, task-I.log and
// status/I (task I's exit status, written by the array script when the shard's sweep ends).
#include <cstdint>
#include <string>
#include <vector>

namespace mavplan::bench::slurm {

struct Submitted {
  std::string array_job, merge_job;
  std::string tasks;  // the --array list, e.g. 1-3 or 2,3
  std::string at;     // local time of submission
};

struct Submission {
  std::string dir;  // absolute output directory (DIR)
  std::string kind, name, bench_file;
  int tasks = 0;
  std::size_t units = 0;
  bool resumable = false;
  std::vector<Submitted> jobs;

  std::string slurmDir() const { return dir + "/slurm"; }
  std::string arrayScript() const { return slurmDir() + "/array.sbatch"; }
  std::string mergeScript() const { return slurmDir() + "/merge.sbatch"; }
  std::string shardDir(int i) const { return dir + "/shards/" + std::to_string(i); }
  std::string statusFile(int i) const { return slurmDir() + "/status/" + std::to_string(i); }
  std::string taskLog(int i) const { return slurmDir() + "/task-" + std::to_string(i) + ".log"; }
};

void writeSubmission(const Submission& s);
// DIR/slurm/submission.json; ConfigError naming it when absent or damaged.
Submission readSubmission(const std::string& dir);

// A shard that has not finished, and why.
struct MissingShard {
  int index = 0;
  std::string why;
};
std::vector<MissingShard> missingShards(const Submission& s);
// "2,3" from the missing shards.
std::string arrayList(const std::vector<MissingShard>& missing);

// sbatch on the PATH and a controller that answers (scontrol ping), else ConfigError.
void requireController();
// Submits the array script (with --array=`tasks`) and the merge script after it; returns the ids.
Submitted submitJobs(const Submission& s, const std::string& tasks);

}  // namespace mavplan::bench::slurm
