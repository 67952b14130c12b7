// The mavplan command line: exit statuses (0 solved, 1 not solved, 2 bad input) and JSON shape.
#include <nlohmann/json.hpp>

#include "test_helpers.hpp"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <set>

namespace {

struct CliRun {
  int status = -1;
  std::string out;
};

// Runs the CLI with `args` (stdout captured, stderr appended to it after a marker).
CliRun runCli(const std::string& args) {
  const std::string err_file = std::string(MAVPLAN_TEST_DATA_DIR) + "/cli_stderr.txt";
  const std::string cmd = std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan " + args + " 2>" + err_file;
  CliRun run;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), pipe)) > 0;) run.out.append(buf.data(), n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream err(err_file);
  run.out += "\n--- stderr ---\n" + std::string(std::istreambuf_iterator<char>(err), {});
  return run;
}

nlohmann::json jsonOf(const CliRun& run) {
  return nlohmann::json::parse(run.out.substr(0, run.out.find("\n--- stderr ---")));
}

const std::string kProblems = std::string(MAVPLAN_SOURCE_DIR) + "/config/problems/";

}  // namespace

TEST(Cli, PluginsJsonListsEveryStockPlannerAndTheUniformSampler) {
  const CliRun run = runCli("plugins --json");
  ASSERT_EQ(run.status, 0) << run.out;
  const auto plugins = jsonOf(run);
  ASSERT_TRUE(plugins.is_array());
  std::set<std::string> types;
  for (const auto& p : plugins) {
    for (const char* key : {"kind", "type", "library", "description", "params"})
      EXPECT_TRUE(p.contains(key)) << key;
    types.insert(p["type"].get<std::string>());
  }
  for (const char* t : {"ompl::geometric::RRTstar", "ompl::geometric::InformedRRTstar",
                        "ompl::geometric::RRTConnect", "ompl::geometric::RRT", "ompl::geometric::BITstar",
                        "ompl::geometric::PRMstar", "ompl::geometric::LazyPRMstar",
                        "ompl::geometric::SORRTstar", "ompl::geometric::FMT", "mavplan::UniformSampler"})
    EXPECT_TRUE(types.count(t)) << t;
  // Planner parameters are read from OMPL's ParamSet, with defaults.
  for (const auto& p : plugins)
    if (p["type"] == "ompl::geometric::RRTstar") {
      bool has_range = false;
      for (const auto& q : p["params"]) has_range = has_range || q["name"] == "range";
      EXPECT_TRUE(has_range);
    }
}

TEST(Cli, PlanJsonHasTheDocumentedKeysAndExitsZeroWhenSolved) {
  const CliRun run = runCli("plan " + kProblems + "boxes.yaml --planner rrtconnect --seed 7 --json");
  ASSERT_EQ(run.status, 0) << run.out;
  const auto r = jsonOf(run);
  for (const char* key : {"planner", "type", "solved", "exact", "time_s", "length_m", "waypoints", "seed"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["planner"], "rrtconnect");
  EXPECT_EQ(r["type"], "ompl::geometric::RRTConnect");
  EXPECT_TRUE(r["solved"].get<bool>());
  EXPECT_EQ(r["seed"].get<std::uint64_t>(), 7u);
  EXPECT_GE(r["waypoints"].size(), 2u);
}

TEST(Cli, UnknownPlannerIdIsBadInputListingValidIds) {
  const CliRun run = runCli("plan " + kProblems + "boxes.yaml --planner rrtstr");
  EXPECT_EQ(run.status, 2) << run.out;
  EXPECT_CONTAINS(run.out, "unknown planner id 'rrtstr'");
  EXPECT_CONTAINS(run.out, "rrtstar");
}

TEST(Cli, MissingProblemFileIsBadInput) {
  const CliRun run = runCli("plan /nonexistent/problem.yaml");
  EXPECT_EQ(run.status, 2) << run.out;
  EXPECT_CONTAINS(run.out, "/nonexistent/problem.yaml: file not found");
}

TEST(Cli, UnreachableGoalExitsOneWithSolvedFalse) {
  const std::string problem = mavplan::test::writeTestFile(
      "cli_unreachable.yaml",
      "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n  obstacles:\n"
      "    - {type: box, center: [8, 8, 6.9], size: [2.4, 2.4, 0.2]}\n"
      "    - {type: box, center: [8, 8, 9.1], size: [2.4, 2.4, 0.2]}\n"
      "    - {type: box, center: [6.9, 8, 8], size: [0.2, 2.4, 2.4]}\n"
      "    - {type: box, center: [9.1, 8, 8], size: [0.2, 2.4, 2.4]}\n"
      "    - {type: box, center: [8, 6.9, 8], size: [2.4, 0.2, 2.4]}\n"
      "    - {type: box, center: [8, 9.1, 8], size: [2.4, 0.2, 2.4]}\n"
      "robot: {shape: sphere, radius_m: 0.2}\nstart: [1, 1, 1]\ngoal: [8, 8, 8]\n");
  const CliRun run = runCli("plan " + problem + " --planner rrtconnect --time-limit 0.2 --json");
  EXPECT_EQ(run.status, 1) << run.out;
  const auto r = jsonOf(run);
  EXPECT_FALSE(r["solved"].get<bool>());
  EXPECT_FALSE(r["exact"].get<bool>());
}

TEST(Cli, BadArgumentsAreBadInput) {
  EXPECT_EQ(runCli("plan").status, 2);
  EXPECT_EQ(runCli("plan " + kProblems + "boxes.yaml --time-limit -1").status, 2);
  EXPECT_EQ(runCli("frobnicate").status, 2);
  EXPECT_EQ(runCli("--help").status, 0);
}

TEST(Cli, PluginsCheckReportsWhatIsWrong) {
  const CliRun bad = runCli("plugins --check /nonexistent/libx.so");
  EXPECT_EQ(bad.status, 2);
  EXPECT_CONTAINS(bad.out, "not found");
  const CliRun good = runCli("plugins --check " + std::string(MAVPLAN_BINARY_DIR) +
                             "/lib/mavplan/plugins/libmavplan_uniform_sampler.so");
  EXPECT_EQ(good.status, 0) << good.out;
  EXPECT_CONTAINS(good.out, "mavplan::UniformSampler");
}
