// `mavplan bench` kind: mission end to end on a tiny mission (6 m line in the empty world, fast
// sim): one row per flight, the summary computed from those rows, bad names rejected before
// any flight. Asserts agreement between outputs, never flight timing or success.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace fs = std::filesystem;

namespace {

using mavplan::test::CliRun;
using mavplan::test::runCli;
using mavplan::test::writeTestFile;

const std::string kData = MAVPLAN_TEST_DATA_DIR;

std::string tinyMission() {
  writeTestFile("mission_bench_planners.yaml",
                "planners:\n  rrtconnect: {type: ompl::geometric::RRTConnect}\n");
  return writeTestFile("mission_bench_line.yaml",
                       "name: tiny_line\n"
                       "drone:\n  type: mavplan::SimDrone\n  params: {world_file: " +
                           std::string(MAVPLAN_SOURCE_DIR) +
                           "/config/sim_worlds/empty.yaml}\n"
                           "map: {type: mavplan::RTreeMap}\n"
                           "planner: rrtconnect\nplanners: mission_bench_planners.yaml\n"
                           "waypoints: [[0, 0, 2], [6, 0, 2]]\n");
}

std::string benchFile(const std::string& name, const std::string& extra) {
  tinyMission();
  return writeTestFile(name + ".yaml", "name: " + name +
                                           "\nkind: mission\nmissions: [mission_bench_line.yaml]\n"
                                           "seeds: [0, 1]\nspeed: 20\ntimeout_s: 120\n" +
                                           extra);
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split(const std::string& line) {  // no quoted fields in these rows but `failure`
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted)
      out.push_back(cell), cell.clear();
    else
      cell += c;
  }
  out.push_back(cell);
  return out;
}

}  // namespace

TEST(BenchMission, CsvRowsAndSummaryAgree) {
  const std::string out = kData + "/bench_mission_out";
  fs::remove_all(out);
  const CliRun run = runCli("bench " + benchFile("bench_mission_tiny", "") + " --out " + out);
  ASSERT_EQ(run.status, 0) << run.all();

  std::ifstream csv(out + "/results.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const std::vector<std::string> header = split(line);
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line))
    if (!line.empty()) rows.push_back(split(line));
  ASSERT_EQ(rows.size(), 2u);
  int successes = 0;
  double cost_sum = 0;
  int costs = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][col("mission")], "tiny_line");
    EXPECT_EQ(rows[i][col("planner")], "rrtconnect");
    EXPECT_EQ(rows[i][col("map")], "mavplan::RTreeMap");
    EXPECT_EQ(rows[i][col("seed")], std::to_string(i));
    const bool success = rows[i][col("success")] == "1";
    EXPECT_EQ(success, rows[i][col("reached_goal")] == "1" && rows[i][col("collisions")] == "0" &&
                           rows[i][col("exit_status")] == "0");
    EXPECT_EQ(success, rows[i][col("failure")].empty()) << rows[i][col("failure")];
    successes += success;
    if (!rows[i][col("path_cost")].empty()) cost_sum += std::stod(rows[i][col("path_cost")]), ++costs;
    // Each flight's own outputs are kept beside the table.
    EXPECT_TRUE(fs::exists(out + "/runs/" + std::to_string(i) + "/summary.json"));
  }
  const std::string summary = readAll(out + "/summary.md");
  EXPECT_NE(
      summary.find("| tiny_line | rrtconnect | mavplan::RTreeMap | 2 | " + std::to_string(successes) + "/2"),
      std::string::npos)
      << summary;
  if (costs > 0) {
    std::ostringstream mean;
    mean << std::fixed << std::setprecision(3) << cost_sum / costs;
    EXPECT_NE(summary.find("path_cost " + mean.str() + " ±"), std::string::npos) << mean.str() << "\n"
                                                                                 << summary;
  }
  EXPECT_TRUE(fs::exists(out + "/plots/path_cost.svg"));
  EXPECT_TRUE(fs::exists(out + "/plots/replan_latency_p99.svg"));
}

TEST(BenchMission, ShardRunsItsSliceOfTheFlights) {
  const std::string out = kData + "/bench_mission_shard";
  fs::remove_all(out);
  const CliRun run =
      runCli("bench " + benchFile("bench_mission_shard", "") + " --out " + out + " --shard 2/2");
  ASSERT_EQ(run.status, 0) << run.all();
  std::ifstream csv(out + "/results.csv");
  std::string header, row, extra;
  std::getline(csv, header);
  ASSERT_TRUE(std::getline(csv, row));
  EXPECT_EQ(row.rfind("1,tiny_line,", 0), 0u) << row;  // index 1 (seed 1) only
  EXPECT_FALSE(std::getline(csv, extra) && !extra.empty()) << extra;
}

TEST(BenchMission, BadNamesAreRejectedBeforeAnyFlight) {
  const std::string out = kData + "/bench_mission_bad";
  fs::remove_all(out);
  const CliRun planner =
      runCli("bench " + benchFile("bench_mission_bad_planner", "planners: [nope]\n") + " --out " + out);
  EXPECT_EQ(planner.status, 2) << planner.all();
  EXPECT_NE(planner.all().find("unknown planner id 'nope'"), std::string::npos) << planner.all();
  EXPECT_NE(planner.all().find("rrtconnect"), std::string::npos) << planner.all();  // the valid ids
  EXPECT_FALSE(fs::exists(out)) << "no flight may start";

  const CliRun map =
      runCli("bench " + benchFile("bench_mission_bad_map", "maps: [mavplan::NoSuchMap]\n") + " --out " + out);
  EXPECT_EQ(map.status, 2) << map.all();
  EXPECT_NE(map.all().find("mavplan::RTreeMap"), std::string::npos) << map.all();
  EXPECT_FALSE(fs::exists(out));

  const CliRun mission = runCli("bench " +
                                writeTestFile("bench_mission_bad_mission.yaml",
                                              "kind: mission\nmissions: [no_such.yaml]\nseeds: [0]\n") +
                                " --out " + out);
  EXPECT_EQ(mission.status, 2) << mission.all();
  EXPECT_NE(mission.all().find("mission file not found"), std::string::npos) << mission.all();
  EXPECT_FALSE(fs::exists(out));

  const CliRun flag = runCli("bench " + benchFile("bench_mission_flag", "") + " --runs 3 --out " + out);
  EXPECT_EQ(flag.status, 2) << flag.all();
  EXPECT_FALSE(fs::exists(out));

  // A lock-step sweep runs on simulated time: a speed means nothing there.
  const CliRun both = runCli("bench " + benchFile("bench_mission_lock_step_speed", "lock_step: true\n") +
                             " --out " + out);  // benchFile's sweeps have a speed
  EXPECT_EQ(both.status, 2) << both.all();
  EXPECT_NE(both.all().find("speed and lock_step exclude each other"), std::string::npos) << both.all();
  EXPECT_FALSE(fs::exists(out));
}

namespace {

std::vector<std::vector<std::string>> csvRows(const std::string& path) {  // header first
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) rows.push_back(split(line));
  return rows;
}

std::string csvBody(const std::string& path) {  // the rows, without the header
  const std::string all = readAll(path);
  return all.substr(all.find('\n') + 1);
}

}  // namespace

// Flights run against the wall clock, so only what does not depend on timing is compared with
// the unsharded sweep: each flight's identity (index, mission, planner, map, seed) and, on this
// robust 6 m line, its outcome (success, reached_goal, collisions, exit_status). The merged CSV
// must hold exactly the shards' rows (byte for byte), and its summary is made from those rows.
TEST(BenchMission, ShardsMergedEqualTheUnshardedSweep) {
  const std::string bench =
      writeTestFile("bench_mission_merge.yaml", (tinyMission(),
                                                 "name: bench_mission_merge\nkind: mission\n"
                                                 "missions: [mission_bench_line.yaml]\n"
                                                 "seeds: [0, 1, 2]\nspeed: 20\ntimeout_s: 120\n"));
  const std::string full = kData + "/bench_mission_m_full", s1 = kData + "/bench_mission_m_s1",
                    s2 = kData + "/bench_mission_m_s2", merged = kData + "/bench_mission_m_merged";
  for (const auto& d : {full, s1, s2, merged}) fs::remove_all(d);
  const CliRun f = runCli("bench " + bench + " --out " + full);
  ASSERT_EQ(f.status, 0) << f.all();
  const CliRun a = runCli("bench " + bench + " --out " + s1 + " --shard 1/2");
  ASSERT_EQ(a.status, 0) << a.all();
  const CliRun b = runCli("bench " + bench + " --out " + s2 + " --shard 2/2");
  ASSERT_EQ(b.status, 0) << b.all();
  EXPECT_NE(readAll(s1 + "/summary.md").find("incomplete"), std::string::npos);
  const CliRun m = runCli("bench merge " + s1 + " " + s2 + " --out " + merged);
  ASSERT_EQ(m.status, 0) << m.all();
  EXPECT_NE(m.out.find("merged 3 of 3 flights"), std::string::npos) << m.all();

  const auto x = csvRows(full + "/results.csv"), y = csvRows(merged + "/results.csv");
  ASSERT_EQ(x.size(), 4u);  // header + 3 flights
  ASSERT_EQ(y.size(), x.size());
  ASSERT_EQ(x[0], y[0]);
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(x[0].begin(), x[0].end(), name) - x[0].begin());
  };
  for (std::size_t i = 1; i < x.size(); ++i)
    for (const char* c : {"index", "mission", "planner", "map", "seed", "success", "reached_goal",
                          "collisions", "exit_status"})
      EXPECT_EQ(x[i][col(c)], y[i][col(c)]) << "row " << i << " column " << c;

  // Merged rows are the shards' rows: shard 1/2 flew indices 0 and 2, shard 2/2 index 1.
  const auto r1 = csvRows(s1 + "/results.csv"), r2 = csvRows(s2 + "/results.csv");
  ASSERT_EQ(r1.size(), 3u);
  ASSERT_EQ(r2.size(), 2u);
  EXPECT_EQ(y[1], r1[1]);
  EXPECT_EQ(y[2], r2[1]);
  EXPECT_EQ(y[3], r1[2]);

  // The summary's group row (flights, successes) matches the unsharded one; nothing missing.
  const std::string sx = readAll(full + "/summary.md"), sy = readAll(merged + "/summary.md");
  int ok = 0;
  for (std::size_t i = 1; i < y.size(); ++i) ok += y[i][col("success")] == "1";
  const std::string group = "| tiny_line | rrtconnect | mavplan::RTreeMap | 3 | " + std::to_string(ok) + "/3";
  EXPECT_NE(sx.find(group), std::string::npos) << sx;
  EXPECT_NE(sy.find(group), std::string::npos) << sy;
  EXPECT_EQ(sy.find("incomplete"), std::string::npos) << sy;
  EXPECT_NE(sy.find("Flights: 3 of 3"), std::string::npos) << sy;
  for (int i = 0; i < 3; ++i)  // every flight's own outputs are gathered too
    EXPECT_TRUE(fs::exists(merged + "/runs/" + std::to_string(i) + "/summary.json")) << i;
  EXPECT_TRUE(fs::exists(merged + "/plots/path_cost.svg"));

  // Merging a merged directory into itself changes no row.
  const std::string before = csvBody(merged + "/results.csv");
  ASSERT_EQ(runCli("bench merge " + merged + " --out " + merged).status, 0);
  EXPECT_EQ(csvBody(merged + "/results.csv"), before);
  EXPECT_TRUE(fs::exists(merged + "/runs/1/summary.json"));
}

TEST(BenchMission, MergeRejectsShardsOfAnotherSweepOrKind) {
  const std::string other =
      writeTestFile("bench_mission_other.yaml", (tinyMission(),
                                                 "name: bench_mission_other\nkind: mission\n"
                                                 "missions: [mission_bench_line.yaml]\n"
                                                 "seeds: [0, 1, 7]\nspeed: 20\ntimeout_s: 120\n"));
  const std::string a = kData + "/bench_mission_x1", b = kData + "/bench_mission_x2";
  fs::remove_all(a);
  fs::remove_all(b);
  ASSERT_EQ(runCli("bench " + benchFile("bench_mission_x", "") + " --out " + a + " --shard 2/2").status, 0);
  ASSERT_EQ(runCli("bench " + other + " --out " + b + " --shard 3/3").status, 0);
  const CliRun m = runCli("bench merge " + a + " " + b + " --out " + kData + "/bench_mission_x_merged");
  EXPECT_EQ(m.status, 2) << m.all();
  EXPECT_NE(m.all().find("not a shard of the same mission sweep"), std::string::npos) << m.all();

  // A planning manifest beside a mission one: refused, naming both kinds.
  fs::create_directories(kData + "/bench_mission_x_planning");
  std::ofstream(kData + "/bench_mission_x_planning/manifest.json") << "{\"bench_name\": \"p\"}\n";
  const CliRun k = runCli("bench merge " + a + " " + kData + "/bench_mission_x_planning --out " + kData +
                          "/bench_mission_x_merged");
  EXPECT_EQ(k.status, 2) << k.all();
  EXPECT_NE(k.all().find("kind: planning"), std::string::npos) << k.all();
}

// The finished flights must succeed below, and the watchdogs count scaled clock seconds (0.5 s
// without odometry: hover): a sanitized build, several times slower, hovers to the mission
// timeout at 20x, so it flies this one at 2x.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
const std::string kInterruptSpeed = "2";
#else
const std::string kInterruptSpeed = "20";
#endif

// Ctrl-C through the shared pool: no new flight starts, the running one is killed and dropped
// (its directory removed), and the outputs hold exactly the finished flights.
TEST(BenchMission, InterruptKeepsEveryFinishedFlight) {
  const std::string bench =
      writeTestFile("bench_mission_sigint.yaml", (tinyMission(),
                                                  "name: bench_mission_sigint\nkind: mission\n"
                                                  "missions: [mission_bench_line.yaml]\n"
                                                  "seeds: {first: 0, count: 50}\nspeed: " +
                                                      kInterruptSpeed + "\n"));
  const std::string out = kData + "/bench_mission_sigint", log = kData + "/bench_mission_sigint.txt";
  fs::remove_all(out);
  const std::string exe = std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    execl(exe.c_str(), exe.c_str(), "bench", bench.c_str(), "--out", out.c_str(), nullptr);
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool first = false;
  while (!first && std::chrono::steady_clock::now() < deadline) {
    int early = 0;
    ASSERT_EQ(waitpid(pid, &early, WNOHANG), 0) << "bench ended early: " << readAll(log);
    first = fs::exists(out + "/runs/0/row.json");
    if (!first) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(first) << readAll(log);
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << readAll(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << readAll(log);
  const auto rows = csvRows(out + "/results.csv");
  ASSERT_GE(rows.size(), 2u) << readAll(log);  // header + at least the first flight
  EXPECT_LT(rows.size(), 51u);
  std::size_t dirs = 0;
  for (const auto& e : fs::directory_iterator(out + "/runs")) {
    ++dirs;
    EXPECT_TRUE(fs::exists(e.path() / "row.json")) << e.path() << ": a cut-short flight must be dropped";
  }
  EXPECT_EQ(dirs, rows.size() - 1) << "every finished flight, and only those, is in the CSV";
  const std::size_t failure = std::find(rows[0].begin(), rows[0].end(), "failure") - rows[0].begin();
  for (std::size_t i = 1; i < rows.size(); ++i)
    EXPECT_EQ(rows[i][failure], "") << "an interrupted flight must not be recorded as failed";
  EXPECT_NE(readAll(out + "/summary.md").find("incomplete"), std::string::npos);
}
