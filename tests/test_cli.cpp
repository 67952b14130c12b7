// The mavplan command line: exit statuses (0 solved, 1 not solved, 2 bad input) and JSON shape.
#include <nlohmann/json.hpp>

#include "test_helpers.hpp"

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

namespace {

using mavplan::test::CliRun;
using mavplan::test::runCli;

nlohmann::json jsonOf(const CliRun& run) { return nlohmann::json::parse(run.out); }

const std::string kProblems = std::string(MAVPLAN_SOURCE_DIR) + "/config/problems/";

}  // namespace

TEST(Cli, PluginsJsonListsEveryStockPlannerAndTheUniformSampler) {
  const CliRun run = runCli("plugins --json");
  ASSERT_EQ(run.status, 0) << run.all();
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
  ASSERT_EQ(run.status, 0) << run.all();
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
  EXPECT_EQ(run.status, 2) << run.all();
  EXPECT_CONTAINS(run.all(), "unknown planner id 'rrtstr'");
  EXPECT_CONTAINS(run.all(), "rrtstar");
}

TEST(Cli, MissingProblemFileIsBadInput) {
  const CliRun run = runCli("plan /nonexistent/problem.yaml");
  EXPECT_EQ(run.status, 2) << run.all();
  EXPECT_CONTAINS(run.all(), "/nonexistent/problem.yaml: file not found");
}

TEST(Cli, UnreachableGoalExitsOneWithSolvedFalse) {
  const std::string problem =
      mavplan::test::writeTestFile("cli_unreachable.yaml", mavplan::test::enclosedGoalProblem());
  const CliRun run = runCli("plan " + problem + " --planner rrtconnect --time-limit 0.2 --json");
  EXPECT_EQ(run.status, 1) << run.all();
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
  EXPECT_CONTAINS(bad.all(), "not found");
  const CliRun good = runCli("plugins --check " + std::string(MAVPLAN_BINARY_DIR) +
                             "/lib/mavplan/plugins/libmavplan_uniform_sampler.so");
  EXPECT_EQ(good.status, 0) << good.all();
  EXPECT_CONTAINS(good.all(), "mavplan::UniformSampler");
}

// --speed is the simulator's real_time_factor: a NaN, zero-ish or huge factor would stall or
// race the simulated clock, so it is refused with the range before anything flies.
TEST(Cli, FlyRefusesASpeedOutsideTheDronesRealTimeFactorRange) {
  const std::string mission = mavplan::test::sourceConfig("missions/line_x.yaml");
  for (const char* speed : {"nan", "0", "1e-9", "1e308"}) {
    const CliRun run = runCli("fly " + mission + " --quiet --out " + std::string(MAVPLAN_TEST_DATA_DIR) +
                              "/fly_bad_speed --speed " + speed);
    EXPECT_EQ(run.status, 2) << speed << ": " << run.all();
    EXPECT_CONTAINS(run.all(), "mavplan: error: ");
    EXPECT_CONTAINS(run.all(), "--speed");
    // Not a number > 0 at all: the option's own check; a number: the drone's range.
    EXPECT_CONTAINS(run.all(), std::string(speed) == "nan" || std::string(speed) == "0"
                                   ? "must be a finite number > 0, got '" + std::string(speed) + "'"
                                   : "real_time_factor in [");
  }
}

// A plugin library cut short would be mapped past its end (SIGBUS on first touch): refused
// with a message before dlopen, in `plugins --check` and in any catalog that finds it.
TEST(Cli, ATruncatedPluginLibraryIsAnErrorNotACrash) {
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/truncated_plugin";
  std::filesystem::create_directories(dir);
  const std::string good = std::string(MAVPLAN_TEST_PLUGIN_DIR) + "/libtest_good.so";
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 4096u);
  for (std::size_t cut : {std::size_t(1024), bytes.size() / 2, bytes.size() - 1}) {
    std::ofstream(dir + "/libtest_cut.so", std::ios::binary | std::ios::trunc) << bytes.substr(0, cut);
    const CliRun check = runCli("plugins --check " + dir + "/libtest_cut.so");
    EXPECT_EQ(check.status, 2) << cut << ": " << check.all();
    EXPECT_CONTAINS(check.all(), "mavplan: error: plugin library");
    const CliRun list = runCli("plugins --plugin-path " + dir);
    EXPECT_EQ(list.status, 0) << cut << ": " << list.all();
    EXPECT_CONTAINS(list.all(), "not loaded");
  }
}

// The flight record's directory is checked before take-off: a bad --out is refused at once,
// not after the whole flight.
TEST(Cli, FlyRefusesAnUnwritableOutBeforeFlying) {
  const std::string file = mavplan::test::writeTestFile("fly_out_is_a_file", "not a directory\n");
  const CliRun run = runCli("fly " + mavplan::test::sourceConfig("missions/line_x.yaml") + " --quiet --out " +
                            file + "/run");
  EXPECT_EQ(run.status, 2) << run.all();
  EXPECT_CONTAINS(run.all(), "--out " + file + "/run: cannot create the directory");
  EXPECT_EQ(run.out.find("mission "), std::string::npos) << "nothing flew: " << run.all();
}

// liboctomap's "Reading binary octree type OcTree" does not reach the user's terminal.
TEST(Cli, LoadingAnOctomapWorldPrintsNothingOnStderr) {
  const CliRun run = runCli("plan " + kProblems + "octomap.yaml --planner rrtconnect");
  EXPECT_EQ(run.status, 0) << run.all();
  EXPECT_EQ(run.err.find("Reading binary octree"), std::string::npos) << run.err;
}
