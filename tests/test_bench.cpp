// `mavplan bench` end to end, on tiny worlds with 0.2 s caps: the OMPL log through the real
// ompl_benchmark_statistics, shards merged vs unsharded, Ctrl-C, summary ratios recomputed
// from the CSV, crashing runs, bad input.
#include "test_helpers.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace {

using mavplan::test::CliRun;
using mavplan::test::runCli;
using mavplan::test::writeTestFile;

const std::string kData = MAVPLAN_TEST_DATA_DIR;

// A 4 m cube with one wall-like box; two queries around it.
std::string tinyWorld() {
  return "world:\n  bounds: {min: [0, 0, 0], max: [4, 4, 4]}\n  resolution_m: 0.1\n"
         "  obstacles:\n    - {type: box, center: [2, 2, 2], size: [0.4, 3, 3]}\n"
         "robot: {shape: sphere, radius_m: 0.2}\nstart: [0.5, 0.5, 0.5]\ngoal: [3.5, 3.5, 3.5]\n";
}

std::string plannersFile() {
  return writeTestFile("bench_planners.yaml",
                       "plugin_path: [" + std::string(MAVPLAN_TEST_PLUGIN_DIR) +
                           "/abort]\n"
                           "planners:\n"
                           "  rrtconnect: {type: ompl::geometric::RRTConnect}\n"
                           "  rrt: {type: ompl::geometric::RRT, params: {range: 1.0}}\n"
                           "  rrtstar: {type: ompl::geometric::RRTstar}\n"
                           "  crasher: {type: test::AbortPlanner}\n"
                           "  hog: {type: test::MemoryHogPlanner}\n");
}

// A bench file in the test data dir; `body` is the experiment part.
std::string benchFile(const std::string& name, const std::string& body) {
  writeTestFile("bench_tiny_world.yaml", tinyWorld());
  return writeTestFile(name + ".yaml", "name: " + name + "\nkind: planning\nplanners_file: " +
                                           plannersFile() + "\nseed: 5\n" + body);
}

const std::string kTwoPlanners =
    "planners: [rrtconnect, rrt]\nreference: rrtconnect\n"
    "worlds:\n  - bench_tiny_world.yaml\n"
    "  - {problem: bench_tiny_world.yaml, queries: [{start: [0.5, 3.5, 0.5], goal: [3.5, 0.5, 3.5]}]}\n"
    "  - {name: inline, world: {bounds: {min: [0, 0, 0], max: [3, 3, 3]}}, robot: {shape: sphere, radius_m: "
    "0.2},\n"
    "     queries: [{start: [0.5, 0.5, 0.5], goal: [2.5, 2.5, 2.5]}, {start: [2.5, 0.5, 0.5], goal: [0.5, "
    "2.5, 2.5]}]}\n"
    "runs: 2\ntime_limit_s: 0.2\n";

std::string outDir(const std::string& name) {
  const std::string dir = kData + "/bench_out_" + name;
  fs::remove_all(dir);
  return dir;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// RFC 4180-ish: quoted fields may hold commas and doubled quotes.
std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        out.back() += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

using Row = std::map<std::string, std::string>;

std::vector<Row> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<Row> rows;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> header = splitCsvLine(line);
  while (std::getline(in, line)) {
    const auto fields = splitCsvLine(line);
    EXPECT_EQ(fields.size(), header.size()) << line;
    Row row;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return std::nan("");
  const double pos = 0.5 * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

// The summary table row of `planner` in the first experiment table, split into cells.
std::vector<std::string> summaryRow(const std::string& summary, const std::string& planner) {
  std::istringstream in(summary);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("| " + planner + " | ", 0) == 0 && line.find('%') != std::string::npos) {
      std::vector<std::string> cells;
      std::stringstream s(line.substr(1));
      for (std::string cell; std::getline(s, cell, '|');) {
        const auto b = cell.find_first_not_of(' '), e = cell.find_last_not_of(' ');
        cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
      }
      return cells;
    }
  ADD_FAILURE() << "no summary row for " << planner;
  return {};
}

}  // namespace

TEST(Bench, OmplLogIsAcceptedByOmplBenchmarkStatisticsWithExpectedPlannersAndRunCounts) {
  const std::string bench = benchFile("bench_log", kTwoPlanners);
  const std::string out = outDir("log");
  const CliRun run = runCli("bench " + bench + " --out " + out + " --jobs 2");
  ASSERT_EQ(run.status, 0) << run.all();
  // 4 problems: the file's own query, the file with a replaced query, the inline world's two.
  std::vector<std::string> logs;
  for (const auto& e : fs::directory_iterator(out + "/ompl")) logs.push_back(e.path().string());
  ASSERT_EQ(logs.size(), 4u);
  std::string cmd = "ompl_benchmark_statistics";
  for (const auto& l : logs) cmd += " " + l;
  const std::string db = out + "/bench.db";
  ASSERT_EQ(std::system((cmd + " -d " + db + " > " + out + "/stats.txt 2>&1").c_str()), 0)
      << "ompl_benchmark_statistics (package ompl-demos) rejected the logs:\n"
      << readAll(out + "/stats.txt");
  const std::string query = out + "/query.txt";
  const std::string py =
      "import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); "
      "[print(e, p, n, s) for e, p, n, s in c.execute('select e.name, p.name, count(*), sum(r.solved) from "
      "runs r "
      "join experiments e on r.experimentid=e.id join plannerConfigs p on r.plannerid=p.id group by e.name, "
      "p.name "
      "order by e.name, p.name')]";
  ASSERT_EQ(std::system(("python3 -c \"" + py + "\" " + db + " > " + query).c_str()), 0);
  const std::string rows = readAll(query);
  for (const char* problem : {"bench_tiny_world", "bench_tiny_world_q0", "inline_q0", "inline_q1"})
    for (const char* planner : {"rrtconnect", "rrt"})
      EXPECT_CONTAINS(rows, std::string("bench_log/") + problem + " " + planner + " 2 2\n");
  std::istringstream lines(rows);
  int count = 0;
  for (std::string l; std::getline(lines, l);) ++count;
  EXPECT_EQ(count, 8) << rows;
}

TEST(Bench, ShardsMergedEqualTheUnshardedRun) {
  const std::string bench = benchFile("bench_shard", kTwoPlanners);
  const std::string full = outDir("full"), s1 = outDir("s1"), s2 = outDir("s2"), merged = outDir("merged");
  ASSERT_EQ(runCli("bench " + bench + " --out " + full + " --jobs 2").status, 0);
  const CliRun a = runCli("bench " + bench + " --out " + s1 + " --shard 1/2");
  ASSERT_EQ(a.status, 0) << a.all();
  ASSERT_EQ(runCli("bench " + bench + " --out " + s2 + " --shard 2/2 --jobs 2").status, 0);
  const CliRun m = runCli("bench merge " + s1 + " " + s2 + " --out " + merged);
  ASSERT_EQ(m.status, 0) << m.all();
  const auto x = readCsv(full + "/results.csv"), y = readCsv(merged + "/results.csv");
  const auto y1 = readCsv(s1 + "/results.csv");
  ASSERT_EQ(x.size(), 16u);
  ASSERT_EQ(y.size(), x.size());
  EXPECT_EQ(y1.size(), 8u);
  // Deterministic per run: identity, seed, outcome and the path (RRT-family runs with a given
  // seed draw the same samples; they stop at the first solution well before the cap).
  for (std::size_t i = 0; i < x.size(); ++i)
    for (const char* col :
         {"index", "experiment", "problem", "world", "planner", "run", "seed", "solved", "status", "length_m",
          "smoothed_length_m", "path_cost", "min_clearance_m", "sampler_samples"})
      EXPECT_EQ(x[i].at(col), y[i].at(col)) << "row " << i << " column " << col;
  std::set<std::string> seeds;
  for (const auto& r : x) seeds.insert(r.at("seed"));
  EXPECT_EQ(seeds.size(), x.size()) << "every run has its own seed";
  // The merged OMPL logs hold every run again.
  EXPECT_TRUE(fs::exists(merged + "/ompl/bench_shard__inline_q1.log"));
  EXPECT_EQ(readAll(merged + "/summary.md").find("incomplete"), std::string::npos);
  EXPECT_NE(readAll(s1 + "/summary.md").find("incomplete"), std::string::npos);
}

TEST(Bench, MergeRejectsShardsOfDifferentSweeps) {
  const std::string bench = benchFile("bench_mismatch", kTwoPlanners);
  const std::string s1 = outDir("mm1"), s2 = outDir("mm2");
  ASSERT_EQ(runCli("bench " + bench + " --out " + s1 + " --shard 1/2 --runs 1").status, 0);
  ASSERT_EQ(runCli("bench " + bench + " --out " + s2 + " --shard 2/2 --runs 1 --seed 9").status, 0);
  const CliRun m = runCli("bench merge " + s1 + " " + s2 + " --out " + outDir("mm"));
  EXPECT_EQ(m.status, 2) << m.all();
  EXPECT_CONTAINS(m.all(), "not a shard of the same sweep");
}

TEST(Bench, SummaryRatiosAreComputedFromTheCsvRows) {
  const std::string bench = benchFile("bench_ratio", kTwoPlanners);
  const std::string out = outDir("ratio");
  ASSERT_EQ(runCli("bench " + bench + " --out " + out + " --runs 3 --jobs 2").status, 0);
  const auto rows = readCsv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 24u);
  std::map<std::string, std::vector<double>> times, ref_len;
  for (const auto& r : rows)
    if (r.at("solved") == "1") {
      times[r.at("planner")].push_back(std::stod(r.at("time_s")) * 1e3);
      if (r.at("planner") == "rrtconnect")
        ref_len[r.at("problem")].push_back(std::stod(r.at("smoothed_length_m")));
    }
  const std::string summary = readAll(out + "/summary.md");
  for (const char* planner : {"rrtconnect", "rrt"}) {
    std::vector<double> ratio;
    int solved = 0, total = 0;
    for (const auto& r : rows) {
      if (r.at("planner") != planner) continue;
      ++total;
      if (r.at("solved") != "1") continue;
      ++solved;
      ratio.push_back(std::stod(r.at("smoothed_length_m")) / median(ref_len[r.at("problem")]));
    }
    const auto cells = summaryRow(summary, planner);
    ASSERT_GE(cells.size(), 7u);
    // planner | success | failed | median | p90 | time / ref | length / ref | ...
    EXPECT_CONTAINS(cells[1], "(" + std::to_string(solved) + "/" + std::to_string(total) + ")");
    EXPECT_NEAR(std::stod(cells[3]), median(times[planner]), 1e-3 + 1e-9);
    EXPECT_NEAR(std::stod(cells[5]), median(times[planner]) / median(times["rrtconnect"]), 0.0006);
    EXPECT_NEAR(std::stod(cells[6]), median(ratio), 0.0005 + 1e-9);
  }
}

TEST(Bench, InterruptKeepsEveryFinishedRun) {
  const std::string bench = benchFile("bench_sigint", kTwoPlanners);
  const std::string out = outDir("sigint");
  const std::string exe = std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan";
  const std::string log = kData + "/bench_sigint_stderr.txt";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    execl(exe.c_str(), exe.c_str(), "bench", bench.c_str(), "--out", out.c_str(), "--runs", "200", nullptr);
    _exit(127);
  }
  // Wait for the first finished run's record, then Ctrl-C (to the parent process only).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool first = false;
  int early = 0;
  while (!first && std::chrono::steady_clock::now() < deadline) {
    ASSERT_EQ(waitpid(pid, &early, WNOHANG), 0) << "bench ended early: " << readAll(log);
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out + "/runs", ec))
      if (e.path().extension() == ".json") first = true;
    if (!first) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(first) << readAll(log);
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << readAll(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << readAll(log);
  const auto rows = readCsv(out + "/results.csv");
  ASSERT_GE(rows.size(), 1u) << readAll(log);
  EXPECT_LT(rows.size(), 1600u);
  std::istringstream jsonl(readAll(out + "/runs.jsonl"));
  std::size_t records = 0;
  for (std::string line; std::getline(jsonl, line);) records += !line.empty();
  EXPECT_EQ(records, rows.size()) << "every finished run, and only those, is in the CSV";
  EXPECT_FALSE(fs::exists(out + "/runs")) << "per-run files are gathered into runs.jsonl";
  for (const auto& r : rows)
    EXPECT_EQ(r.at("failure"), "") << "an interrupted run must not be recorded as failed";
  EXPECT_CONTAINS(readAll(out + "/summary.md"), "incomplete");
}

TEST(Bench, ResumeRunsOnlyTheMissingRunsAndRefusesAnotherSweep) {
  const std::string bench = benchFile("bench_resume", kTwoPlanners);
  const std::string out = outDir("resume");
  ASSERT_EQ(runCli("bench " + bench + " --out " + out + " --runs 1").status, 0);
  const auto before = readCsv(out + "/results.csv");
  ASSERT_EQ(before.size(), 8u);
  // Drop three finished runs, as if the sweep had been interrupted before them.
  std::istringstream in(readAll(out + "/runs.jsonl"));
  std::string kept;
  int line_no = 0;
  for (std::string line; std::getline(in, line); ++line_no)
    if (line_no % 3 != 1) kept += line + "\n";
  std::ofstream(out + "/runs.jsonl") << kept;
  const CliRun resumed = runCli("bench " + bench + " --out " + out + " --runs 1 --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.all();
  EXPECT_CONTAINS(resumed.all(), "resuming: 5 finished runs kept");
  EXPECT_CONTAINS(resumed.all(), "3 runs");
  const auto after = readCsv(out + "/results.csv");
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i)
    for (const char* col : {"index", "planner", "problem", "seed", "solved", "length_m"})
      EXPECT_EQ(after[i].at(col), before[i].at(col)) << "row " << i << " " << col;
  const CliRun other = runCli("bench " + bench + " --out " + out + " --runs 2 --resume");
  EXPECT_EQ(other.status, 2) << other.all();
  EXPECT_CONTAINS(other.all(), "holds a different sweep");
}

TEST(Bench, CrashingRunIsRecordedAsFailedAndTheSweepGoesOn) {
  const std::string bench = benchFile("bench_crash",
                                      "planners: [rrtconnect, crasher]\nworlds: [bench_tiny_world.yaml]\n"
                                      "runs: 2\ntime_limit_s: 0.2\n");
  const std::string out = outDir("crash");
  const CliRun run = runCli("bench " + bench + " --out " + out);
  ASSERT_EQ(run.status, 0) << run.all();
  const auto rows = readCsv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) {
    if (r.at("planner") == "crasher") {
      EXPECT_EQ(r.at("solved"), "0");
      EXPECT_EQ(r.at("status"), "Crash");
      EXPECT_CONTAINS(r.at("failure"), "crashed: signal " + std::to_string(SIGABRT));
      EXPECT_EQ(r.at("type"), "test::AbortPlanner");
    } else {
      EXPECT_EQ(r.at("solved"), "1") << r.at("failure");
      EXPECT_EQ(r.at("failure"), "");
    }
  }
  EXPECT_CONTAINS(readAll(out + "/summary.md"), "Failed runs (2)");
  EXPECT_CONTAINS(run.all(), "2 failed");
}

TEST(Bench, RunsOverTheMemoryCapAreRecordedAsFailed) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The cap is an address-space limit (RLIMIT_AS); ASan and TSan reserve terabytes of shadow
  // memory at start-up, so under them no capped run can start at all.
  GTEST_SKIP() << "an address-space cap cannot hold a sanitized process's shadow memory";
#endif
  // 300 MB of address space: enough to start and plan, not for the hog's 8 GB.
  const std::string bench = benchFile("bench_memcap",
                                      "planners: [hog, rrtconnect]\nworlds: [bench_tiny_world.yaml]\n"
                                      "runs: 1\ntime_limit_s: 0.2\nmemory_limit_mb: 300\n");
  const std::string out = outDir("memcap");
  const CliRun run = runCli("bench " + bench + " --out " + out);
  ASSERT_EQ(run.status, 0) << run.all();
  const auto rows = readCsv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("planner"), "hog");
  EXPECT_EQ(rows[0].at("solved"), "0");
  EXPECT_EQ(rows[0].at("failure"), "out of memory (memory cap 300 MB)");
  EXPECT_EQ(rows[1].at("solved"), "1") << rows[1].at("failure");
}

TEST(Bench, RunsThatCannotEvenStartUnderTheMemoryCapAreRecordedAsFailed) {
  // 8 MB of address space cannot map the executable's libraries.
  const std::string bench = benchFile("bench_memcap_start",
                                      "planners: [rrtconnect]\nworlds: [bench_tiny_world.yaml]\n"
                                      "runs: 1\ntime_limit_s: 0.2\nmemory_limit_mb: 8\n");
  const std::string out = outDir("memcap_start");
  const CliRun run = runCli("bench " + bench + " --out " + out);
  ASSERT_EQ(run.status, 0) << run.all();
  const auto rows = readCsv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("solved"), "0");
  EXPECT_CONTAINS(rows[0].at("failure"), "memory cap 8 MB");
}

TEST(Bench, TimeBudgetRecordsCostOverTimeAndProgressInTheLog) {
  const std::string bench = benchFile("bench_budget",
                                      "planners: [rrtstar, rrtconnect]\nworlds: [bench_tiny_world.yaml]\n"
                                      "runs: 1\ntermination: time_budget\ntime_limit_s: 0.2\n");
  const std::string out = outDir("budget");
  ASSERT_EQ(runCli("bench " + bench + " --out " + out).status, 0);
  const auto rows = readCsv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.at("solved"), "1");
    EXPECT_GE(std::stoi(r.at("improvements")), 1);
    if (r.at("planner") == "rrtstar") {
      EXPECT_GE(std::stod(r.at("time_s")), 0.2);  // the whole budget
    }
  }
  const std::string log = readAll(out + "/ompl/bench_budget__bench_tiny_world.log");
  EXPECT_CONTAINS(log, "2 progress properties for each run\nbest cost REAL\ntime REAL\n");
  EXPECT_TRUE(fs::exists(out + "/plots/bench_budget_cost_over_time.svg"));
  EXPECT_CONTAINS(readAll(out + "/plots/bench_budget_time.svg"), "<svg");
}

TEST(Bench, UnknownPlannerIsRejectedBeforeAnyRunWithTheValidIds) {
  const std::string bench =
      benchFile("bench_badplanner", "planners: [rrtconnect, rrtstr]\nworlds: [bench_tiny_world.yaml]\n");
  const std::string out = outDir("badplanner");
  const CliRun run = runCli("bench " + bench + " --out " + out);
  EXPECT_EQ(run.status, 2) << run.all();
  EXPECT_CONTAINS(run.all(), "unknown planner id 'rrtstr'; valid ids: ");
  EXPECT_CONTAINS(run.all(), "crasher");
  EXPECT_CONTAINS(run.all(), "bench_badplanner.yaml:");  // file:line:col
  EXPECT_FALSE(fs::exists(out));
}

TEST(Bench, UnknownWorldFileAndBadShardAreRejected) {
  const CliRun missing = runCli(
      "bench " + benchFile("bench_badworld", "planners: [rrtconnect]\nworlds: [no_such_world.yaml]\n") +
      " --out " + outDir("badworld"));
  EXPECT_EQ(missing.status, 2) << missing.all();
  EXPECT_CONTAINS(missing.all(), "no_such_world.yaml");
  const std::string ok = benchFile("bench_badshard", kTwoPlanners);
  const CliRun shard = runCli("bench " + ok + " --out " + outDir("badshard") + " --shard 3/2");
  EXPECT_EQ(shard.status, 2) << shard.all();
  EXPECT_CONTAINS(shard.all(), "--shard '3/2'");
  const CliRun key = runCli("bench " + benchFile("bench_badkey", kTwoPlanners + "time_limit: 1\n"));
  EXPECT_EQ(key.status, 2) << key.all();
  EXPECT_CONTAINS(key.all(), "time_limit: unknown key");
}

TEST(Bench, OtherKindsSayTheyAreNotAvailableInThisBuild) {
  // kind: mission is built in now (test_bench_mission.cpp): a file without missions is refused
  // by the mission bench itself, not as an unavailable kind.
  const std::string bench = writeTestFile("bench_mission_kind.yaml", "name: m\nkind: mission\n");
  const CliRun run = runCli("bench " + bench);
  EXPECT_EQ(run.status, 2) << run.all();
  EXPECT_CONTAINS(run.all(), "missions");
  EXPECT_EQ(run.all().find("not available in this build"), std::string::npos) << run.all();
  const CliRun bad = runCli("bench " + writeTestFile("bench_bad_kind.yaml", "kind: plannning\n"));
  EXPECT_EQ(bad.status, 2) << bad.all();
  EXPECT_CONTAINS(bad.all(), "planning, mapping, mission");
}
