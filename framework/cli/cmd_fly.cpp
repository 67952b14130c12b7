// `mavplan fly MISSION.yaml`: flies a mission with the replanning executive and writes its
// results (summary.json, CSV logs, flight.svg). Exit 0 only when the goal is reached with no
// collision.
#include "commands.hpp"
#include "validators.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/executive/mission.hpp>

#include <ompl/util/Console.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace mavplan::cli {

namespace {

struct FlyOptions {
  std::string mission;
  std::string out;
  std::uint64_t seed = 0;
  double speed = 1.0;
  std::string planner;
  std::string map;
  bool lock_step = false;
  bool quiet = false;
};

std::atomic<bool> g_interrupted{false};
void onFlyInterrupt(int) { g_interrupted = true; }

std::string defaultOutDir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream s;
  s << "runs/" << name << "-" << std::put_time(&tm, "%Y%m%d-%H%M%S");
  return s.str();
}

// "" when `dir` can be created (if missing) and a file written in it; else why not.
std::string unwritableReason(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create the directory (" + ec.message() + ")";
  const std::string probe = dir + "/.mavplan_write_probe";
  if (!std::ofstream(probe)) return "cannot write files in it";
  std::filesystem::remove(probe, ec);
  return "";
}

int run(const FlyOptions& o, const CLI::App& cmd) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  executive::MissionSpec spec;
  try {
    spec = executive::loadMission(o.mission);
  } catch (const ConfigError& e) {
    std::cerr << "mavplan: error: " << e.what() << "\n";
    return 2;
  }
  // The flight record goes to `dir`: checked writable before take-off, so a bad --out cannot
  // lose a whole flight after it is flown.
  const std::string dir = o.out.empty() ? defaultOutDir(spec.name) : o.out;
  if (const std::string why = unwritableReason(dir); !why.empty()) {
    std::cerr << "mavplan: error: --out " << dir << ": " << why << "\n";
    return 2;
  }
  executive::MissionOptions options;
  if (cmd.count("--seed")) options.seed = o.seed;
  if (cmd.count("--speed")) options.speed = o.speed;
  if (!o.planner.empty()) options.planner = o.planner;
  if (!o.map.empty()) options.map_type = o.map;
  options.lock_step = o.lock_step;
  options.interrupt = &g_interrupted;
  options.record_dir = dir;  // streamed as flown: flat memory however long the flight
  options.warn = [](const std::string& w) { std::cerr << "mavplan: warning: " << w << "\n"; };
  const bool tty = !o.quiet;
  options.progress = [tty](const executive::Progress& p) {
    if (!tty) return;
    std::cerr << "\r  t " << std::fixed << std::setprecision(1) << std::setw(6) << p.t_s << " s   to go "
              << std::setw(6) << p.distance_to_go_m << " m   replans " << std::setw(3) << p.replans << "   "
              << std::left << std::setw(15) << executive::toString(p.state) << std::right << std::flush;
  };
  // Ctrl-C, `kill` and a closed terminal all end the flight the same way: hover, write every
  // output, exit (a process manager's SIGTERM must not lose the flight record).
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, onFlyInterrupt);
  const auto t0 = std::chrono::steady_clock::now();
  executive::MissionResult result = executive::runMission(spec, options);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
  if (tty) std::cerr << "\n";
  executive::writeMissionOutputs(result, dir);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << std::fixed << std::setprecision(2);
  std::cout << "mission   " << result.name << " (planner " << result.planner_id << ", map " << result.map_type
            << ", seed " << result.seed;
  if (o.lock_step)
    std::cout << ", lock-step)\n";  // simulated time, as fast as the machine allows
  else
    std::cout << ", speed x" << result.speed << ")\n";
  std::cout << "result    " << (result.reached_goal ? "goal reached" : "goal NOT reached") << " ("
            << result.final_state << (result.reason.empty() ? "" : ": " + result.reason) << "), "
            << result.collisions << " collisions, min clearance " << result.min_clearance_m << " m\n";
  for (std::size_t i = 0; i < result.contacts.size() && i < 3; ++i) {
    const auto& c = result.contacts[i];
    std::cout << "contact   t " << c.t_s << " s with " << c.obstacle << " at (" << c.position.x() << ", "
              << c.position.y() << ", " << c.position.z() << ")\n";
  }
  std::cout << "flight    " << result.flight_time_s << " s, " << result.distance_m << " m, path cost "
            << result.path_cost << ", " << result.command_rate_hz << " commands/s (" << wall_s
            << " s wall)\n";
  std::cout << "replans   " << result.replans << " (" << result.replan_failures << " failed), latency ms p50 "
            << result.replan_latency_ms.p50 << " p99 " << result.replan_latency_ms.p99 << " max "
            << result.replan_latency_ms.max << " (one request: p99 " << result.request_latency_ms.p99
            << "); planner ms p50 " << result.planner_time_ms.p50 << " p99 " << result.planner_time_ms.p99
            << "\n";
  std::cout << "output    " << dir
            << "/ (summary.json, trajectory.csv, commands.csv, cycles.csv, events.csv, flight.svg)\n";
  return result.reached_goal && result.collisions == 0 ? 0 : 1;
}

}  // namespace

void addFlyCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<FlyOptions>();
  CLI::App* cmd = app.add_subcommand(
      "fly", "Fly a mission (drone + map + perception + planner) with the replanning executive");
  cmd->add_option("mission", o->mission, "mission YAML (config/missions/)")
      ->required();  // missing, a directory, a FIFO...: loadMission says which
  cmd->add_option("--out", o->out, "output directory (default runs/<name>-<time>/)");
  cmd->add_option("--seed", o->seed, "seed for the simulator and the planner")->check(kUnsigned);
  cmd->add_option("--speed", o->speed, "simulated seconds per wall second (the drone's real_time_factor)")
      ->check(kPositive);
  cmd->add_option("--planner", o->planner, "planner registry id (overrides the mission's)");
  cmd->add_option("--map", o->map, "map plugin type (overrides the mission's), e.g. mavplan::RingBufferMap");
  cmd->add_flag(
      "--lock-step", o->lock_step,
      "replayable flight: the simulator and the executive stepped by one thread on simulated time (the "
      "same seed gives the same trajectory.csv; latencies are not real-time)");
  cmd->add_flag("--quiet", o->quiet, "no progress line");
  cmd->callback([o, cmd, &action] { action = [o, cmd] { return run(*o, *cmd); }; });
}

}  // namespace mavplan::cli
