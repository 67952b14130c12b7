// `mavplan bench` kind: mission end to end on a tiny mission (6 m line in the empty world, fast
// sim): one row per flight, the summary computed from those rows, bad names rejected before
// any flight. Asserts agreement between outputs, never flight timing or success.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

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
}
