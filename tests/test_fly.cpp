// Integration: short missions flown by the executive with the simulator drone (lidar, perception
// pipeline, R-tree map, a registry planner), at a high real-time factor to keep test time small.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mavplan/errors.hpp>
#include <mavplan/executive/mission.hpp>
#include <nlohmann/json.hpp>

#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include "test_helpers.hpp"

namespace {

using namespace mavplan::executive;

const std::string kDir = std::string(MAVPLAN_TEST_DATA_DIR) + "/fly";

// Whole, then renamed into place: tests in parallel processes write the same files.
std::string write(const std::string& name, const std::string& text) {
  return mavplan::test::writeTestFile("fly/" + name, text);
}

// A 24 m line at 2 m, with two trunks on it and/or a ball crossing it at x = 16.
std::string shortMission(bool trunks, bool ball, const std::string& extra = "") {
  std::string world = "bounds: {min: [-5, -10, 0], max: [30, 10, 10]}\nground: true\n";
  if (trunks)
    world += R"(obstacles:
  - {type: cylinder, center: [7, 0.2, 3], radius: 0.25, height: 6}
  - {type: cylinder, center: [11, -0.3, 3], radius: 0.3, height: 6}
)";
  if (ball)
    world += R"(moving_obstacles:
  - shape: {type: sphere, radius: 0.4}
    motion: {pattern: line, from: [16, -6, 2], to: [16, 6, 2], speed_mps: 1.0}
)";
  const std::string tag = std::string(trunks ? "t" : "") + (ball ? "b" : "") + (extra.empty() ? "" : "m");
  write("short_world_" + tag + ".yaml", world);
  return write("short_" + tag + ".yaml", R"(name: short
drone: {type: mavplan::SimDrone, params: {world_file: short_world_)" +
                                             tag + R"(.yaml, real_time_factor: 6}}
map: {type: mavplan::RTreeMap}
perception: {merge_scans: 3, obs_avoid_distance_m: 5.0, resolution_m: 0.2, ground: {method: height, height_m: 0.3}}
planner: rrtconnect
planners: )" + std::string(MAVPLAN_SOURCE_DIR) +
                                             R"(/config/planners.yaml
estimator: {replanning_distance_m: 8.0, obs_avoid_distance_m: 5.0, delta_m: 0.6}
controller: {max_speed_mps: 1.5, max_accel_mps2: 2.0}
timeouts: {mission_s: 120}
waypoints: [[0, 0, 2], [24, 0, 2]]
)" + extra);
}

// The watchdogs count scaled clock seconds (0.5 s without odometry: hover), so at 6x a sanitized
// build (several times slower) hovers on stale odometry all mission long; fly those in real time.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
const std::optional<double> kSpeed = 1.0;
#else
const std::optional<double> kSpeed;  // the mission's own real_time_factor
#endif

void flySeeds(const std::string& mission, std::initializer_list<std::uint64_t> seeds, bool expect_replans) {
  const MissionSpec spec = loadMission(mission);
  for (std::uint64_t seed : seeds) {
    MissionOptions options;
    options.seed = seed;
    options.speed = kSpeed;
    const MissionResult r = runMission(spec, options);
    if (!r.reached_goal || r.collisions > 0)  // what happened, for the log
      for (const auto& e : r.run.events)
        std::cerr << "  " << e.t_s << " " << e.type << " " << e.detail << "\n";
    EXPECT_TRUE(r.reached_goal) << "seed " << seed << ": " << r.final_state << " " << r.reason;
    EXPECT_EQ(r.collisions, 0u) << "seed " << seed;
    if (expect_replans) {
      EXPECT_GE(r.replans, 1u) << "seed " << seed << ": the trunks are on the path";
    }
    EXPECT_GT(r.min_clearance_m, 0.0);
    EXPECT_GT(r.distance_m, 20.0);
    EXPECT_GT(r.run.clouds, 10u);
    ASSERT_TRUE(r.sketch);
    if (seed == *seeds.begin()) {
      const std::string out = kDir + "/out";
      writeMissionOutputs(r, out);
      for (const char* f : {"summary.json", "trajectory.csv", "commands.csv", "events.csv", "flight.svg"})
        EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
      const auto j = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
      for (const char* k : {"reached_goal", "collisions", "min_clearance_m", "flight_time_s", "distance_m",
                            "replans", "replan_latency_ms", "planner_time_ms", "path_cost"})
        EXPECT_TRUE(j.contains(k)) << k;
      EXPECT_TRUE(j["replan_latency_ms"].contains("p99"));
    }
  }
}

TEST(Fly, StaticTrunksOnThePathSeveralSeeds) { flySeeds(shortMission(true, false), {1, 2, 3}, true); }

TEST(Fly, AMovingObstacleCrossesThePath) {
  const std::string mission = shortMission(false, true);
  flySeeds(mission, {1, 2}, false);
}

TEST(Fly, AMovingObstacleCrossesThePathMotionAware) {
  const std::string mission = shortMission(false, true, "motion: {enabled: true}\n");
  EXPECT_TRUE(loadMission(mission).executive.motion.enabled);
  flySeeds(mission, {1, 2}, false);
  // Its parameters are checked like the others.
  const std::string bad = shortMission(false, true, "motion: {enabled: true, voxel_m: 0}\n");
  try {
    loadMission(bad);
    FAIL() << "accepted voxel_m: 0";
  } catch (const mavplan::Error& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_m"), std::string::npos) << e.what();
  }
  // The retired symmetric window and an inverted field of view are named too.
  for (const auto& [key, text] : {std::pair<std::string, std::string>{"time_window_s", "time_window_s: 1.0"},
                                  {"fov_down_deg", "fov_down_deg: 20"}}) {
    try {
      loadMission(shortMission(false, true, "motion: {enabled: true, " + text + "}\n"));
      FAIL() << "accepted " << text;
    } catch (const mavplan::Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

// The speed cap (docs/reliability.md): a config asking for more flies at the cap, with a
// warning; a sensor that cannot see far enough, or scans too slowly, refuses before take-off.
// The campaign's scenario families (tools/families.py) are missions like any other.
TEST(Fly, EveryScenarioFamilyMissionLoads) {
  const std::string dir = std::string(MAVPLAN_SOURCE_DIR) + "/config/missions/families";
  std::size_t families = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const MissionSpec spec = loadMission(e.path().string());
    EXPECT_TRUE(spec.executive.motion.enabled);
    EXPECT_EQ(spec.name, e.path().stem().string());
    ++families;
  }
  EXPECT_GE(families, 18u);
  // Their twins with the paper's policy (motion off), for the campaign's comparison.
  std::size_t twins = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/motion_off")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_FALSE(loadMission(e.path().string()).executive.motion.enabled);
    ++twins;
  }
  EXPECT_EQ(twins, families + 2);  // and forest, long_range
}

// A 10 m out-and-back with a 2 m wide U-turn in open space: the turn speed cap
// (controller.max_lateral_accel_mps2, turn_lead_s) keeps the flown path within kHairpinBoundM of
// T_target (docs/tracking.md states the bound); the turn taken at max_accel_mps2 with no lead,
// as before the cap, swings wide of it.
constexpr double kHairpinBoundM = 0.25;
MissionResult flyHairpin(const std::string& controller_extra) {
  write("hairpin_world.yaml", "bounds: {min: [-5, -10, 0], max: [20, 10, 10]}\nground: true\n");
  const std::string tag = controller_extra.empty() ? "capped" : "uncapped";
  const std::string mission = write("hairpin_" + tag + ".yaml", R"(name: hairpin
drone: {type: mavplan::SimDrone, params: {world_file: hairpin_world.yaml, real_time_factor: 6}}
map: {type: mavplan::RTreeMap}
planner: rrtconnect
planners: )" + std::string(MAVPLAN_SOURCE_DIR) + R"(/config/planners.yaml
estimator: {replanning_distance_m: 8.0, obs_avoid_distance_m: 5.0, delta_m: 0.6}
controller: {max_speed_mps: 2.5, max_accel_mps2: 2.0)" + controller_extra +
                                                                    R"(}
timeouts: {mission_s: 120}
waypoints: [[0, 0, 2], [10, 0, 2], [10, 2, 2], [0, 2, 2]]
)");
  MissionOptions options;
  options.speed = kSpeed;
  return runMission(loadMission(mission), options);
}

TEST(Fly, TheTurnSpeedCapKeepsAHairpinWithinItsStatedBound) {
  const MissionResult capped = flyHairpin("");
  ASSERT_TRUE(capped.reached_goal) << capped.reason;
  EXPECT_GT(capped.cross_track_m.count, 100u);  // every Following cycle is measured
  EXPECT_LE(capped.cross_track_m.max, kHairpinBoundM);
  const MissionResult uncapped = flyHairpin(", max_lateral_accel_mps2: 2.0, turn_lead_s: 0");
  ASSERT_TRUE(uncapped.reached_goal) << uncapped.reason;
  EXPECT_GT(uncapped.cross_track_m.max, kHairpinBoundM);
  // The lateral acceleration the commands asked for stays near the cap: |dv/dt x v| / |v|.
  double peak = 0.0;
  const auto& cmds = capped.run.commands;
  for (std::size_t i = 2; i < cmds.size(); ++i) {
    const double dt = cmds[i].t_s - cmds[i - 2].t_s;
    const mavplan::Vec3 v = cmds[i - 1].command.velocity_mps;
    if (dt <= 0.0 || v.norm() < 0.5 || cmds[i].t_s < capped.run.takeoff_s + 1.0) continue;
    const mavplan::Vec3 acc = (cmds[i].command.velocity_mps - cmds[i - 2].command.velocity_mps) / dt;
    peak = std::max(peak, acc.cross(v).norm() / v.norm());
  }
  EXPECT_LE(peak, 2.0 + 1e-6);  // max_accel_mps2 bounds it in any case
  EXPECT_GT(peak, 0.2);         // the U-turn was flown as a turn
  std::cout << "hairpin cross-track max: capped " << capped.cross_track_m.max << " m, uncapped "
            << uncapped.cross_track_m.max << " m; peak commanded lateral acceleration " << peak << " m/s^2\n";
}

TEST(Fly, NoConfigFliesFasterThanTheVehicleCanStopInsideWhatItHasSeen) {
  MissionSpec spec = loadMission(shortMission(true, false));
  spec.executive.controller.max_speed_mps = 10.0;
  MissionOptions options;
  options.seed = 1;
  options.speed = kSpeed;
  std::vector<std::string> told;
  options.warn = [&](const std::string& w) { told.push_back(w); };
  const MissionResult r = runMission(spec, options);
  ASSERT_FALSE(told.empty());
  EXPECT_CONTAINS(told[0], "controller.max_speed_mps 10.00 m/s lowered to the safe speed");
  EXPECT_EQ(r.warnings, told);
  EXPECT_GT(r.safe_speed_mps, 1.0);
  EXPECT_LT(r.safe_speed_mps, 3.0);
  double fastest = 0.0;
  for (const auto& c : r.run.commands) fastest = std::max(fastest, c.command.velocity_mps.norm());
  EXPECT_LE(fastest, r.safe_speed_mps + 1e-9);
  EXPECT_EQ(r.collisions, 0u);

  for (const auto& [key, value, why] :
       {std::tuple<const char*, double, const char*>{"lidar_max_range_m", 0.5, "no speed is safe"},
        {"lidar_rate_hz", 0.1, "the sensor scans every 10.00 s but timeouts.clouds_s"}}) {
    MissionSpec bad = loadMission(shortMission(true, false));
    bad.drone_params.set(key, value);
    try {
      runMission(bad, options);
      FAIL() << key << " " << value << " flew";
    } catch (const mavplan::ConfigError& e) {
      EXPECT_CONTAINS(std::string(e.what()), why);
    }
  }
}

TEST(Fly, BadMissionFilesNameTheProblem) {
  const std::string base = shortMission(true, true);
  std::string text;
  {
    std::ifstream in(base);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expectError = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string t = text;
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    try {
      loadMission(write("bad.yaml", t));
      FAIL() << "accepted: " << to;
    } catch (const mavplan::Error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  expectError("max_speed_mps: 1.5", "max_sped_mps: 1.5", "max_sped_mps");
  expectError("mavplan::RTreeMap", "mavplan::NoSuchMap", "mavplan::NoSuchMap");
  expectError("real_time_factor: 6", "real_time_factor: -6", "real_time_factor");
  expectError("[[0, 0, 2], [24, 0, 2]]", "[[0, 0, 2]]", "two waypoints");
}

}  // namespace

// A process manager's SIGTERM and a closed terminal's SIGHUP end a flight as Ctrl-C does: the
// vehicle hovers, every output is written, and the exit status says the goal was not reached.
TEST(Fly, SigtermAndSighupMidFlightHoverAndWriteTheFlightRecord) {
  const std::string mission = shortMission(false, false);
  const std::string exe = std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan";
  for (int sig : {SIGTERM, SIGHUP}) {
    const std::string out = kDir + "/signal_" + std::to_string(sig), log = out + ".log";
    std::filesystem::remove_all(out);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      execl(exe.c_str(), exe.c_str(), "fly", mission.c_str(), "--out", out.c_str(), "--speed", "1", "--quiet",
            nullptr);
      _exit(127);
    }
    // 24 m at 1.5 m/s: about 19 s in the air at speed 1. Past the take-off (2-3 s), before the goal.
    std::this_thread::sleep_for(std::chrono::seconds(6));
    int early = 0;
    ASSERT_EQ(waitpid(pid, &early, WNOHANG), 0) << "fly ended before the signal";
    ASSERT_EQ(kill(pid, sig), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    std::stringstream text;
    text << std::ifstream(log).rdbuf();
    ASSERT_TRUE(WIFEXITED(status)) << "signal " << sig << " killed the process: " << text.str();
    EXPECT_EQ(WEXITSTATUS(status), 1) << text.str();  // goal not reached
    ASSERT_TRUE(std::filesystem::exists(out + "/summary.json")) << text.str();
    const auto j = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
    EXPECT_FALSE(j["reached_goal"].get<bool>());
    EXPECT_EQ(j["reason"].get<std::string>(), "stopped");
    EXPECT_EQ(j["collisions"].get<int>(), 0);
    for (const char* f : {"trajectory.csv", "commands.csv", "events.csv", "flight.svg"})
      EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
}

namespace {
// The longest stretch the vehicle stood still (below 0.1 m/s) after take-off while still short
// of x_before, and the executive states the commands were sent in meanwhile.
struct Stop {
  double duration_s = 0.0;
  std::set<ExecState> states;
};
Stop longestStopBefore(const MissionResult& r, double x_before) {
  Stop best, current;
  double since = -1.0;
  for (const auto& s : r.run.trajectory) {
    const bool still =
        s.t_s > r.run.takeoff_s + 1.0 && s.position.x() < x_before && s.velocity_mps.norm() < 0.1;
    if (!still) {
      since = -1.0;
      continue;
    }
    if (since < 0.0) since = s.t_s, current = Stop{};
    current.duration_s = s.t_s - since;
    if (current.duration_s > best.duration_s) {
      current.states.clear();
      for (const auto& c : r.run.commands)
        if (c.t_s >= since && c.t_s <= s.t_s) current.states.insert(c.state);
      best = current;
    }
  }
  return best;
}

MissionResult flyDoorway(const std::string& space_time) {
  MissionSpec spec = loadMission(std::string(MAVPLAN_SOURCE_DIR) + "/config/missions/doorway.yaml");
  spec.executive.motion.space_time = space_time;
  MissionOptions options;
  options.seed = 1;
  // Lock-step: the same flight however slow the build (a sanitized simulator in real time fell
  // behind the cart and never met it at the door).
  options.lock_step = true;
  return runMission(spec, options);
}
}  // namespace

// Issue 15: a cart patrols in front of the only door of a wall (config/sim_worlds/doorway.yaml).
// With the space-time stage the vehicle waits for it on a schedule: it stands still before the
// door for seconds in state `following` (no hovering, no failed replan meanwhile) and then goes
// through behind the cart. Without the stage it never waits on a schedule: it detours round the
// cart's prediction or hovers between failed replans.
TEST(Fly, ABlockedDoorwayIsPassedByWaitingNotHovering) {
  const MissionResult timed = flyDoorway("first");
  ASSERT_TRUE(timed.reached_goal) << timed.reason;
  EXPECT_EQ(timed.collisions, 0u);
  EXPECT_GE(timed.run.timed_replans, 1u);
  EXPECT_GE(timed.run.waited_s, 2.0);
  const Stop wait = longestStopBefore(timed, 9.5);  // the wall's face is at x = 9.8
  EXPECT_GE(wait.duration_s, 2.0);
  EXPECT_EQ(wait.states, std::set<ExecState>{ExecState::Following});

  const MissionResult plain = flyDoorway("off");
  ASSERT_TRUE(plain.reached_goal) << plain.reason;
  EXPECT_EQ(plain.collisions, 0u);
  EXPECT_EQ(plain.run.timed_replans, 0u);
  EXPECT_EQ(plain.run.waited_s, 0.0);
  const Stop held = longestStopBefore(plain, 9.5);
  const bool waited_while_following =
      held.duration_s >= 2.0 && held.states.count(ExecState::Following) && held.states.size() == 1;
  EXPECT_FALSE(waited_while_following);
  std::cout << "doorway: timed " << timed.run.waited_s << " s waited (longest stop " << wait.duration_s
            << " s), path cost " << timed.path_cost << "; without the stage path cost " << plain.path_cost
            << ", " << plain.replan_failures << " failed replans, longest stop " << held.duration_s << " s\n";
}

namespace {
std::string fileText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
// events.csv without its wall-clock columns and details (latencies, call times): when and what.
std::string eventTimes(const std::string& path) {
  std::ifstream in(path);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.find(',', line.find(',') + 1)) + "\n";
  return out;
}
}  // namespace

// Issue 15: a lock-step flight replays from its seed. Two flights of forest_moving (trunks and
// three movers: tracking, prediction, space-time and spatial replans) with one seed, each its
// own process: the same trajectory.csv byte for byte, the same events at the same times.
TEST(Fly, ALockStepFlightReplaysFromItsSeedByteForByte) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // A lock-step flight does all of the simulator's work (every scan ray-cast) in one thread:
  // under TSan-Debug forest_moving took 12 min per flight. The doorway (20 m, a cart) is shorter.
  const std::string mission = "missions/doorway.yaml";
  const long min_lines = 100;
#else
  const std::string mission = "missions/forest_moving.yaml";
  const long min_lines = 300;  // 15 Hz over a 40 s flight
#endif
  std::vector<std::string> out;
  for (const char* run : {"a", "b"}) {
    out.push_back(kDir + "/lock_step_" + run);
    std::filesystem::remove_all(out.back());
    const mavplan::test::CliRun r = mavplan::test::runCli(
        "fly " + mavplan::test::sourceConfig(mission) + " --lock-step --seed 3 --quiet --out " + out.back());
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_CONTAINS(fileText(out.back() + "/summary.json"), "\"reached_goal\": true");
  }
  const std::string a = fileText(out[0] + "/trajectory.csv"), b = fileText(out[1] + "/trajectory.csv");
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), min_lines);
  EXPECT_TRUE(a == b) << "trajectory.csv differs between two lock-step flights of one seed";
  EXPECT_EQ(eventTimes(out[0] + "/events.csv"), eventTimes(out[1] + "/events.csv"));
  // The simulator knows where its movers go: the tracker's predictions are scored against it.
  // The movers (forest_moving: two crossing the route and a circling pole; the doorway: a cart)
  // are tracked 1 s ahead to within a few decimetres while their motion is smooth
  // (docs/prediction.md).
  const auto j = nlohmann::json::parse(std::ifstream(out[0] + "/summary.json"));
  ASSERT_TRUE(j.contains("prediction_error_m")) << j.dump(2);
  const auto& p = j["prediction_error_m"];
  EXPECT_GT(p["matched_tracks"].get<int>(), 0);
  EXPECT_GT(p["1s"]["count"].get<int>(), 50);
  EXPECT_LT(p["steady"]["1s"]["p50"].get<double>(), 0.4);
  EXPECT_LE(p["steady"]["1s"]["p50"].get<double>(), p["steady"]["3s"]["p50"].get<double>());
}
