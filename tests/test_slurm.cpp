// `mavplan bench --slurm N` on a one-node Slurm cluster the test brings up on this machine
// (tools/slurm/local_cluster.sh, its own munge, ports and state; down at the end even on
// failure): a planning and a mission bench as arrays of 3 tasks merge to the unsharded run's
// results; a task cancelled with scancel is a missing shard that `bench resubmit` completes;
// bad input is exit 2 before anything is submitted.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace {

using mavplan::test::CliRun;
using mavplan::test::runCli;
using mavplan::test::writeTestFile;

const std::string kData = MAVPLAN_TEST_DATA_DIR;

std::string shell(const std::string& cmd, int* status = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  const int raw = p ? pclose(p) : -1;
  if (status) *status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return out;
}

// The cluster for this test process, SLURM_CONF exported; down when destroyed.
class LocalCluster {
 public:
  LocalCluster() : state_(kData + "/slurm_" + std::to_string(::getpid())) {
    int status = 0;
    log_ = shell(script() + " up " + state_, &status);
    const auto at = log_.find("export SLURM_CONF=");
    if (status == 0 && at != std::string::npos) {
      conf_ = log_.substr(at + 18, log_.find('\n', at) - at - 18);
      ::setenv("SLURM_CONF", conf_.c_str(), 1);
    }
  }
  ~LocalCluster() { shell(script() + " down " + state_); }
  bool up() const { return !conf_.empty(); }
  const std::string& log() const { return log_; }

 private:
  static std::string script() { return std::string(MAVPLAN_SOURCE_DIR) + "/tools/slurm/local_cluster.sh"; }
  std::string state_, conf_, log_;
};

#define REQUIRE_CLUSTER(cluster)                                                                          \
  if (::geteuid() != 0) GTEST_SKIP() << "the local Slurm cluster needs root (slurmd runs jobs as users)"; \
  LocalCluster cluster;                                                                                   \
  ASSERT_TRUE(cluster.up()) << cluster.log()

// Job ids from the submission's last line pair ("submitted job array A (...) and merge job M").
std::pair<std::string, std::string> jobIds(const std::string& out) {
  const auto a = out.find("job array "), m = out.find("merge job ");
  if (a == std::string::npos || m == std::string::npos) return {};
  auto word = [&](std::size_t at) { return out.substr(at, out.find_first_of(" (\n", at) - at); };
  return {word(a + 10), word(m + 10)};
}

// Until squeue lists none of the jobs (done, failed or cancelled), at most `timeout_s`.
bool waitForJobs(const std::vector<std::string>& ids, double timeout_s = 600.0) {
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (shell("squeue -h -j " + list + " -o %i").find_first_not_of(" \n") == std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return false;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

using Row = std::map<std::string, std::string>;
// Plain CSV (the columns compared here hold no quoted commas).
std::vector<Row> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<Row> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> f(1);
    bool quoted = false;
    for (char c : l) {
      if (c == '"')
        quoted = !quoted;
      else if (c == ',' && !quoted)
        f.emplace_back();
      else
        f.back() += c;
    }
    return f;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const auto f = split(line);
    Row r;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) r[header[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

void expectSameColumns(const std::vector<Row>& x, const std::vector<Row>& y,
                       const std::vector<std::string>& cols) {
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    for (const std::string& c : cols) EXPECT_EQ(x[i].at(c), y[i].at(c)) << "row " << i << " column " << c;
}

// 4 queries x 2 planners x 2 runs = 16 runs, each stopping at its first solution.
std::string planningBench(const std::string& name, const std::string& extra = "") {
  writeTestFile("slurm_world.yaml",
                "world:\n  bounds: {min: [0, 0, 0], max: [4, 4, 4]}\n  resolution_m: 0.1\n"
                "  obstacles:\n    - {type: box, center: [2, 2, 2], size: [0.4, 3, 3]}\n"
                "robot: {shape: sphere, radius_m: 0.2}\nstart: [0.5, 0.5, 0.5]\ngoal: [3.5, 3.5, 3.5]\n");
  const std::string planners = writeTestFile("slurm_planners.yaml",
                                             "planners:\n  rrtconnect: {type: ompl::geometric::RRTConnect}\n"
                                             "  rrt: {type: ompl::geometric::RRT, params: {range: 1.0}}\n");
  return writeTestFile(
      name + ".yaml",
      "name: " + name + "\nkind: planning\nplanners_file: " + planners +
          "\nseed: 5\nplanners: [rrtconnect, rrt]\nreference: rrtconnect\n"
          "worlds:\n  - slurm_world.yaml\n"
          "  - {problem: slurm_world.yaml, queries: [{start: [0.5, 3.5, 0.5], goal: [3.5, 0.5, 3.5]},"
          " {start: [3.5, 3.5, 0.5], goal: [0.5, 0.5, 3.5]}, {start: [0.5, 3.5, 3.5], goal: [3.5, "
          "0.5, 0.5]}]}\n"
          "runs: 2\ntime_limit_s: 0.5\n" +
          extra);
}

const std::vector<std::string> kPlanningColumns{
    "index",  "experiment", "problem",  "planner",           "run",       "seed",
    "solved", "status",     "length_m", "smoothed_length_m", "path_cost", "min_clearance_m"};

std::string outDir(const std::string& name) {
  const std::string dir = kData + "/slurm_out_" + name;
  fs::remove_all(dir);
  return dir;
}

TEST(Slurm, APlanningBenchAsAnArrayOfThreeTasksMergesToTheUnshardedRun) {
  REQUIRE_CLUSTER(cluster);
  const std::string bench = planningBench("slurm_planning");
  const std::string full = outDir("planning_full"), dir = outDir("planning");
  ASSERT_EQ(runCli("bench " + bench + " --out " + full + " --jobs 2").status, 0);
  const CliRun s = runCli("bench " + bench + " --slurm 3 --out " + dir);
  ASSERT_EQ(s.status, 0) << s.all();
  const auto [array, merge] = jobIds(s.out);
  ASSERT_FALSE(array.empty()) << s.all();
  ASSERT_TRUE(waitForJobs({array, merge})) << shell("squeue");
  EXPECT_NE(readAll(dir + "/slurm/merge.log").find("merged 16 of 16 runs"), std::string::npos)
      << readAll(dir + "/slurm/merge.log");
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(readAll(dir + "/slurm/status/" + std::to_string(i)), "0\n") << i;
  expectSameColumns(readCsv(full + "/results.csv"), readCsv(dir + "/results.csv"), kPlanningColumns);
  EXPECT_EQ(readAll(dir + "/summary.md").find("incomplete"), std::string::npos);
  // What was submitted is on disk: the scripts and the ids.
  EXPECT_NE(readAll(dir + "/slurm/array.sbatch").find("#SBATCH --array=1-3"), std::string::npos);
  EXPECT_NE(readAll(dir + "/slurm/submission.json").find("\"array_job\": \"" + array + "\""),
            std::string::npos);
}

TEST(Slurm, AMissionBenchAsAnArrayOfThreeTasksMergesToTheUnshardedSweep) {
  REQUIRE_CLUSTER(cluster);
  writeTestFile("slurm_mission_planners.yaml",
                "planners:\n  rrtconnect: {type: ompl::geometric::RRTConnect}\n");
  writeTestFile("slurm_line.yaml",
                "name: tiny_line\ndrone:\n  type: mavplan::SimDrone\n  params: {world_file: " +
                    std::string(MAVPLAN_SOURCE_DIR) +
                    "/config/sim_worlds/empty.yaml}\nmap: {type: mavplan::RTreeMap}\n"
                    "planner: rrtconnect\nplanners: slurm_mission_planners.yaml\n"
                    "waypoints: [[0, 0, 2], [6, 0, 2]]\n");
  const std::string bench = writeTestFile("slurm_mission.yaml",
                                          "name: slurm_mission\nkind: mission\nmissions: [slurm_line.yaml]\n"
                                          "seeds: [0, 1, 2]\nspeed: 20\ntimeout_s: 120\n");
  const std::string full = outDir("mission_full"), dir = outDir("mission");
  ASSERT_EQ(runCli("bench " + bench + " --out " + full).status, 0);
  const CliRun s = runCli("bench " + bench + " --slurm 3 --out " + dir);
  ASSERT_EQ(s.status, 0) << s.all();
  const auto [array, merge] = jobIds(s.out);
  ASSERT_TRUE(waitForJobs({array, merge})) << shell("squeue");
  EXPECT_NE(readAll(dir + "/slurm/merge.log").find("merged 3 of 3 flights"), std::string::npos)
      << readAll(dir + "/slurm/merge.log");
  // Flights run on the wall clock: identity and outcome, as `bench merge` states.
  expectSameColumns(
      readCsv(full + "/results.csv"), readCsv(dir + "/results.csv"),
      {"index", "mission", "planner", "map", "seed", "success", "reached_goal", "collisions", "exit_status"});
}

TEST(Slurm, ACancelledTaskIsAMissingShardThatResubmitCompletes) {
  REQUIRE_CLUSTER(cluster);
  const std::string bench = planningBench("slurm_cancel");
  const std::string full = outDir("cancel_full"), dir = outDir("cancel");
  ASSERT_EQ(runCli("bench " + bench + " --out " + full + " --jobs 2").status, 0);
  // Submitted held (sbatch reads SBATCH_HOLD), so task 2 is cancelled before it can finish.
  ::setenv("SBATCH_HOLD", "1", 1);
  const CliRun s = runCli("bench " + bench + " --slurm 3 --out " + dir);
  ::unsetenv("SBATCH_HOLD");
  ASSERT_EQ(s.status, 0) << s.all();
  const auto [array, merge] = jobIds(s.out);
  ASSERT_FALSE(array.empty()) << s.all();
  shell("scancel " + array + "_2");
  shell("scontrol release " + array + " " + merge);
  ASSERT_TRUE(waitForJobs({array, merge})) << shell("squeue");
  const std::string merge_log = readAll(dir + "/slurm/merge.log");
  EXPECT_NE(merge_log.find("1 of 3 shards missing"), std::string::npos) << merge_log;
  EXPECT_NE(merge_log.find("shard 2: no exit status"), std::string::npos) << merge_log;
  EXPECT_NE(merge_log.find("mavplan bench resubmit " + fs::absolute(dir).lexically_normal().string()),
            std::string::npos)
      << merge_log;
  EXPECT_NE(readAll(dir + "/summary.md").find("incomplete"), std::string::npos);
  const CliRun c = runCli("bench collect " + dir);
  EXPECT_EQ(c.status, 1) << c.all();
  // Only shard 2 again; then everything is in.
  const CliRun r = runCli("bench resubmit " + dir);
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.out.find("resubmitted shards 2 as job array"), std::string::npos) << r.all();
  const auto [array2, merge2] = jobIds("job array " + r.out.substr(r.out.find("job array ") + 10));
  ASSERT_TRUE(waitForJobs({array2, merge2})) << shell("squeue");
  EXPECT_NE(readAll(dir + "/slurm/merge.log").find("merged 16 of 16 runs"), std::string::npos)
      << readAll(dir + "/slurm/merge.log");
  expectSameColumns(readCsv(full + "/results.csv"), readCsv(dir + "/results.csv"), kPlanningColumns);
  EXPECT_EQ(runCli("bench resubmit " + dir).out.find("nothing to resubmit"), 0u);
}

TEST(Slurm, BadInputIsAClearErrorBeforeAnythingIsSubmitted) {
  const std::string bench = planningBench("slurm_bad");
  // N < 1 and N above the run count: before any Slurm program is asked.
  CliRun r = runCli("bench " + bench + " --slurm 0 --out " + outDir("bad0"));
  EXPECT_EQ(r.status, 2) << r.all();
  r = runCli("bench " + bench + " --slurm 17 --out " + outDir("bad17"));
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_NE(r.err.find("more tasks than the bench's 16 units"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(kData + "/slurm_out_bad17/slurm/submission.json"));
  // No sbatch on the PATH.
  const std::string path = std::getenv("PATH");
  ::setenv("PATH", "/nonexistent", 1);
  r = runCli("bench " + bench + " --slurm 2 --out " + outDir("nosbatch"));
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_NE(r.err.find("no sbatch on the PATH"), std::string::npos) << r.err;
  // A controller nobody runs (a config naming a closed port).
  if (::access("/usr/bin/sbatch", X_OK) == 0) {
    const std::string conf =
        writeTestFile("slurm_dead.conf",
                      "ClusterName=dead\nSlurmctldHost=localhost(127.0.0.1)\nSlurmctldPort=9\n"
                      "AuthType=auth/munge\nAuthInfo=socket=/nonexistent\nNodeName=n CPUs=1\n"
                      "PartitionName=p Nodes=n Default=YES\n");
    ::setenv("SLURM_CONF", conf.c_str(), 1);
    r = runCli("bench " + bench + " --slurm 2 --out " + outDir("dead"));
    ::unsetenv("SLURM_CONF");
    EXPECT_EQ(r.status, 2) << r.all();
    EXPECT_NE(r.err.find("no Slurm controller answers"), std::string::npos) << r.err;
  }
  // --slurm takes no --jobs/--shard; Slurm options need --slurm.
  EXPECT_EQ(runCli("bench " + bench + " --slurm 2 --jobs 2").status, 2);
  EXPECT_EQ(runCli("bench " + bench + " --partition x").status, 2);
  // --dry-run prints both scripts and submits nothing, with or without Slurm.
  const std::string dry = outDir("dry");
  r = runCli("bench " + bench + " --slurm 4 --cpus 2 --out " + dry + " --dry-run");
  EXPECT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.out.find("#SBATCH --array=1-4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--shard \"$i/4\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--resume"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#SBATCH --cpus-per-task=2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bench collect"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dry + "/slurm/submission.json"));
}

TEST(Slurm, AnUnknownPartitionIsAClearError) {
  REQUIRE_CLUSTER(cluster);
  const CliRun r = runCli("bench " + planningBench("slurm_partition") + " --slurm 2 --partition gpu --out " +
                          outDir("partition"));
  EXPECT_EQ(r.status, 2) << r.all();
  EXPECT_NE(r.err.find("unknown partition 'gpu' (the cluster has: local)"), std::string::npos) << r.err;
}

}  // namespace
