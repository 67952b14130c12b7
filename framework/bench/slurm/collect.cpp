// `mavplan bench collect DIR` (the merge job) and `mavplan bench resubmit DIR`.
#include "slurm.hpp"
#include "submission.hpp"

#include <mavplan/errors.hpp>

#include <iostream>

namespace mavplan::bench::slurm {

namespace {
void reportMissing(const Submission& s, const std::vector<MissingShard>& missing) {
  std::cout << missing.size() << " of " << s.tasks << " shards missing:\n";
  for (const MissingShard& m : missing) std::cout << "  shard " << m.index << ": " << m.why << "\n";
  std::cout << "resubmit only those" << (s.resumable ? " (each keeps the runs it finished: --resume)" : "")
            << ":\n  mavplan bench resubmit " << s.dir << "\n";
}
}  // namespace

int collect(const std::string& dir) {
  const Submission s = readSubmission(dir);
  const std::vector<MissingShard> missing = missingShards(s);
  std::vector<std::string> done;
  for (int i = 1; i <= s.tasks; ++i) {
    bool is_missing = false;
    for (const MissingShard& m : missing) is_missing |= m.index == i;
    if (!is_missing) done.push_back(s.shardDir(i));
  }
  int status = 0;
  if (!done.empty()) status = findBenchKind(s.kind).merge(done, s.dir, "mavplan bench collect " + s.dir);
  if (missing.empty()) return status;
  reportMissing(s, missing);
  return 1;
}

int resubmit(const std::string& dir, bool dry_run) {
  Submission s = readSubmission(dir);
  const std::vector<MissingShard> missing = missingShards(s);
  if (missing.empty()) {
    std::cout << "nothing to resubmit: every shard finished (`mavplan bench collect " << s.dir
              << "` merges them)\n";
    return 0;
  }
  const std::string tasks = arrayList(missing);
  if (dry_run) {
    std::cout << "would submit: sbatch --array=" << tasks << " " << s.arrayScript()
              << "\n              sbatch --dependency=afterany:<that job> " << s.mergeScript() << "\n";
    return 0;
  }
  requireController();
  s.jobs.push_back(submitJobs(s, tasks));
  writeSubmission(s);
  const Submitted& b = s.jobs.back();
  std::cout << "resubmitted shards " << tasks << " as job array " << b.array_job << " and merge job "
            << b.merge_job << " -> " << s.dir << "\n";
  return 0;
}

}  // namespace mavplan::bench::slurm
