// `mavplan bench` kind: mission. Every flight is a child `mavplan fly` process (fork + exec of
// this executable) writing runs/<index>/summary.json: OMPL takes its seed once per process, so a
// child per flight is what makes `--seed` reproduce a flight, and a crash or hang costs only that
// flight. The pool follows cmd_bench_pool.cpp's protocol: own process group per child (a
// terminal's Ctrl-C reaches only this process), wall timeout -> SIGKILL + failed row, SIGINT or
// SIGTERM -> no new flights, unfinished ones killed and dropped, outputs from the finished ones.
// A separate pool (not runPool) because runPool is bound to the planning kind's `bench-run`.
#include "cmd_bench_mission.hpp"

#include "cmd_bench.hpp"
#include "cmd_bench_plots.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/executive/mission.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/registry.hpp>

#include <ompl/util/Console.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

namespace mavplan::cli {

namespace fs = std::filesystem;

namespace {

struct MissionBench {
  std::string file, name;
  std::vector<std::string> missions;  // absolute paths
  std::vector<std::string> mission_names;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> planners;  // empty: each mission's own
  std::vector<std::string> maps;      // empty: each mission's own
  std::optional<double> speed;
  double timeout_s = 600.0;
};

struct Flight {
  std::size_t index = 0;
  std::size_t mission = 0;
  std::uint64_t seed = 0;
  std::string planner, map;  // resolved (never empty)
};

struct FlightRow {
  Flight flight;
  bool reached_goal = false;
  long long collisions = -1;
  double min_clearance_m = NAN, flight_time_s = NAN, distance_m = NAN;
  long long replans = -1;
  double latency_p50 = NAN, latency_p99 = NAN, latency_max = NAN;
  double planner_p50 = NAN, planner_p99 = NAN, path_cost = NAN;
  int exit_status = -1;  // fly's: 0 goal without collision, 1 not; -1 no normal exit
  std::string failure;   // the flight's reason (fly's `reason`) or why the process failed
  bool success() const { return reached_goal && collisions == 0 && exit_status == 0; }
};

std::vector<std::uint64_t> readSeeds(const ConfigNode& n) {
  std::vector<std::uint64_t> seeds;
  if (n.isSequence()) {
    for (const ConfigNode& e : n.elements()) seeds.push_back(static_cast<std::uint64_t>(e.asInt(0)));
  } else if (n.isMap()) {
    n.allowOnly({"first", "count"});
    const long long first = n.required("first").asInt(0), count = n.required("count").asInt(1, 100000);
    for (long long s = first; s < first + count; ++s) seeds.push_back(static_cast<std::uint64_t>(s));
  } else {
    throw ConfigError(n.where() + ": seeds: expected a list [0, 1, 2] or {first: 0, count: 20}");
  }
  if (seeds.empty()) throw ConfigError(n.where() + ": seeds: empty");
  return seeds;
}

std::vector<std::string> readStrings(const ConfigNode& n) {
  std::vector<std::string> out;
  if (!n.isSequence()) throw ConfigError(n.where() + ": expected a list");
  for (const ConfigNode& e : n.elements()) out.push_back(e.asString());
  if (out.empty()) throw ConfigError(n.where() + ": empty list");
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Parses the file and checks every mission, planner id and map type: nothing flies otherwise.
MissionBench loadMissionBench(const std::string& path, std::vector<Flight>& flights) {
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly({"name", "kind", "missions", "seeds", "planners", "maps", "speed", "timeout_s"});
  MissionBench b;
  b.file = fs::absolute(path).string();
  b.name = root.getString("name", fs::path(path).stem().string());
  const ConfigNode missions = root.required("missions");
  for (const ConfigNode& m : missions.elements()) b.missions.push_back(m.resolvePath(m.asString()));
  if (b.missions.empty()) throw ConfigError(missions.where() + ": missions: empty list");
  b.seeds = readSeeds(root.required("seeds"));
  if (auto p = root.optional("planners")) b.planners = readStrings(*p);
  if (auto m = root.optional("maps")) b.maps = readStrings(*m);
  if (root.has("speed")) b.speed = root.required("speed").asDouble(1e-3, 1e4);
  b.timeout_s = root.getDouble("timeout_s", 600.0, 1.0, 1e6);

  const PluginCatalog catalog;
  for (const std::string& type : b.maps) {
    const auto known = catalog.types(PluginKind::Map);
    if (std::find(known.begin(), known.end(), type) == known.end())
      throw ConfigError(root.required("maps").where() + ": unknown map type '" + type +
                        "' (known: " + joined(known) + ")");
  }
  std::map<std::string, PlannerRegistry> registries;  // by registry file
  for (std::size_t mi = 0; mi < b.missions.size(); ++mi) {
    if (!fs::exists(b.missions[mi]))
      throw ConfigError(missions.elements()[mi].where() + ": mission file not found: " + b.missions[mi]);
    const executive::MissionSpec spec = executive::loadMission(b.missions[mi]);
    b.mission_names.push_back(spec.name);
    const std::string reg_file =
        spec.planners_file.empty() ? PlannerRegistry::defaultFile() : spec.planners_file;
    auto it = registries.find(reg_file);
    if (it == registries.end()) it = registries.emplace(reg_file, PlannerRegistry::fromFile(reg_file)).first;
    const PlannerRegistry& reg = it->second;
    std::vector<std::string> planners = b.planners;
    if (planners.empty())
      planners = {spec.replanner.planner_id.empty() ? reg.defaultPlannerId() : spec.replanner.planner_id};
    for (const std::string& id : planners) {
      const auto ids = reg.plannerIds();
      if (std::find(ids.begin(), ids.end(), id) == ids.end())
        throw ConfigError(path + ": planners: unknown planner id '" + id + "' for mission " + spec.name +
                          " (" + reg_file + " has: " + joined(ids) + ")");
    }
    const std::vector<std::string> maps = b.maps.empty() ? std::vector<std::string>{spec.map_type} : b.maps;
    // Order: mission, seed, planner, map, so a partial sweep covers every planner and map evenly.
    for (std::uint64_t seed : b.seeds)
      for (const auto& planner : planners)
        for (const auto& map : maps) flights.push_back({flights.size(), mi, seed, planner, map});
  }
  return b;
}

volatile std::sig_atomic_t g_interrupted = 0;
void onMissionBenchInterrupt(int) { g_interrupted = 1; }

std::string selfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("mavplan") : p.string();
}

pid_t launch(const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);  // only async-signal-safe calls until exec
  const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  execv(args[0].c_str(), argv.data());
  _exit(127);
}

double num(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}
double num(const nlohmann::json& j, const char* key, const char* sub) {
  return j.contains(key) && j[key].is_object() ? num(j[key], sub) : NAN;
}

std::string lastLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.find_first_not_of(" \r\t") != std::string::npos) last = line;
  const auto cr = last.find_last_of('\r');  // progress lines: keep the text after the last \r
  if (cr != std::string::npos) last = last.substr(cr + 1);
  return last.size() > 300 ? last.substr(0, 300) + "..." : last;
}

FlightRow collect(const Flight& f, const std::string& dir, int status, bool timed_out, double timeout_s) {
  FlightRow row;
  row.flight = f;
  const bool exited = WIFEXITED(status);
  row.exit_status = exited ? WEXITSTATUS(status) : -1;
  std::ifstream in(dir + "/summary.json");
  if (exited && (row.exit_status == 0 || row.exit_status == 1) && in) {
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      row.reached_goal = j.value("reached_goal", false);
      row.collisions = j.value("collisions", -1LL);
      row.min_clearance_m = num(j, "min_clearance_m");
      row.flight_time_s = num(j, "flight_time_s");
      row.distance_m = num(j, "distance_m");
      row.replans = j.value("replans", -1LL);
      // A flight without replans has no latencies: blank, not 0 (summary.json gives zeros).
      const bool has_latency = num(j, "replan_latency_ms", "count") > 0;
      const bool has_planner = num(j, "planner_time_ms", "count") > 0;
      row.latency_p50 = num(j, "replan_latency_ms", "p50");
      row.latency_p99 = num(j, "replan_latency_ms", "p99");
      row.latency_max = num(j, "replan_latency_ms", "max");
      row.planner_p50 = num(j, "planner_time_ms", "p50");
      row.planner_p99 = num(j, "planner_time_ms", "p99");
      row.path_cost = num(j, "path_cost");
      if (!has_latency) row.latency_p50 = row.latency_p99 = row.latency_max = NAN;
      if (!has_planner) row.planner_p50 = row.planner_p99 = NAN;
      if (!row.success()) {
        std::string reason = j.value("reason", std::string());
        if (reason.empty()) reason = j.value("final_state", std::string("goal not reached"));
        row.failure = row.collisions > 0 ? std::to_string(row.collisions) + " collisions; " + reason : reason;
      }
      return row;
    } catch (const std::exception& e) {
      row.failure = std::string("unreadable summary.json: ") + e.what();
      return row;
    }
  }
  if (timed_out)
    row.failure = "wall timeout: killed after " + bench::fmt(timeout_s, 0) + " s (timeout_s)";
  else if (WIFSIGNALED(status))
    row.failure =
        "crashed: signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  else
    row.failure = "exited with status " + std::to_string(row.exit_status);
  const std::string tail = lastLine(dir + "/fly.log");
  if (!tail.empty() && !timed_out) row.failure += ": " + tail;
  return row;
}

std::vector<FlightRow> flyAll(const MissionBench& b, const std::vector<Flight>& flights,
                              const std::string& out, int jobs, bool& interrupted) {
  const std::string exe = selfExe();
  struct sigaction sa {};
  sa.sa_handler = onMissionBenchInterrupt;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  g_interrupted = 0;
  struct Active {
    pid_t pid;
    Flight flight;
    std::chrono::steady_clock::time_point started;
    bool timed_out = false;
  };
  std::vector<FlightRow> rows;
  std::vector<Active> active;
  std::size_t next = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto dirOf = [&](const Flight& f) { return out + "/runs/" + std::to_string(f.index); };
  auto progress = [&] {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = rows.empty() ? 0.0 : elapsed / rows.size() * (flights.size() - rows.size());
    const FlightRow& r = rows.back();
    std::cerr << "[" << rows.size() << "/" << flights.size() << "] " << bench::fmt(elapsed, 0)
              << " s elapsed, ~" << bench::fmt(eta, 0) << " s left"
              << (failed ? ", " + std::to_string(failed) + " failed" : "") << "  ("
              << b.mission_names[r.flight.mission] << " " << r.flight.planner << " seed " << r.flight.seed
              << ": " << (r.success() ? "ok" : r.failure) << ")\n";
  };
  while (!g_interrupted && (next < flights.size() || !active.empty())) {
    while (!g_interrupted && next < flights.size() && static_cast<int>(active.size()) < jobs) {
      const Flight& f = flights[next++];
      const std::string dir = dirOf(f);
      fs::remove_all(dir);
      fs::create_directories(dir);
      std::vector<std::string> args = {exe,
                                       "fly",
                                       b.missions[f.mission],
                                       "--out",
                                       dir,
                                       "--seed",
                                       std::to_string(f.seed),
                                       "--planner",
                                       f.planner,
                                       "--map",
                                       f.map,
                                       "--quiet"};
      if (b.speed) args.insert(args.end(), {"--speed", bench::fmt(*b.speed, 6)});
      const pid_t pid = launch(args, dir + "/fly.log");
      if (pid < 0) throw Error(std::string("fork failed: ") + std::strerror(errno));
      active.push_back({pid, f, std::chrono::steady_clock::now()});
    }
    bool reaped = false;
    for (auto it = active.begin(); it != active.end();) {
      int status = 0;
      const pid_t r = waitpid(it->pid, &status, WNOHANG);
      if (r == 0) {
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
        if (!it->timed_out && wall > b.timeout_s) {
          kill(it->pid, SIGKILL);
          it->timed_out = true;
        }
        ++it;
        continue;
      }
      rows.push_back(collect(it->flight, dirOf(it->flight), status, it->timed_out, b.timeout_s));
      failed += !rows.back().success();
      progress();
      it = active.erase(it);
      reaped = true;
    }
    if (!reaped && !active.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  interrupted = g_interrupted != 0;
  for (auto& a : active) {  // interrupted: cut-short flights are dropped, not failures
    int status = 0;
    kill(a.pid, SIGKILL);
    waitpid(a.pid, &status, 0);
    fs::remove_all(dirOf(a.flight));
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  std::sort(rows.begin(), rows.end(),
            [](const FlightRow& a, const FlightRow& c) { return a.flight.index < c.flight.index; });
  return rows;
}

std::string csvEscape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
std::string csvNum(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}
std::string csvInt(long long v) { return v < 0 ? "" : std::to_string(v); }

void writeCsv(const std::string& path, const MissionBench& b, const std::vector<FlightRow>& rows) {
  std::ofstream out(path);
  out << "index,mission,planner,map,seed,success,reached_goal,collisions,min_clearance_m,flight_time_s,"
         "distance_m,replans,replan_latency_p50_ms,replan_latency_p99_ms,replan_latency_max_ms,"
         "planner_time_p50_ms,planner_time_p99_ms,path_cost,exit_status,failure\n";
  for (const FlightRow& r : rows)
    out << r.flight.index << "," << csvEscape(b.mission_names[r.flight.mission]) << ","
        << csvEscape(r.flight.planner) << "," << csvEscape(r.flight.map) << "," << r.flight.seed << ","
        << r.success() << "," << r.reached_goal << "," << csvInt(r.collisions) << ","
        << csvNum(r.min_clearance_m) << "," << csvNum(r.flight_time_s) << "," << csvNum(r.distance_m) << ","
        << csvInt(r.replans) << "," << csvNum(r.latency_p50) << "," << csvNum(r.latency_p99) << ","
        << csvNum(r.latency_max) << "," << csvNum(r.planner_p50) << "," << csvNum(r.planner_p99) << ","
        << csvNum(r.path_cost) << "," << r.exit_status << "," << csvEscape(r.failure) << "\n";
  if (!out) throw Error("cannot write " + path);
}

void meanStd(const std::vector<double>& v, double& mean, double& sd) {
  std::vector<double> x;
  for (double d : v)
    if (std::isfinite(d)) x.push_back(d);
  mean = sd = NAN;
  if (x.empty()) return;
  double s = 0;
  for (double d : x) s += d;
  mean = s / x.size();
  if (x.size() < 2) return;
  double ss = 0;
  for (double d : x) ss += (d - mean) * (d - mean);
  sd = std::sqrt(ss / (x.size() - 1));
}

std::string groupKey(const MissionBench& b, const FlightRow& r) {
  return b.mission_names[r.flight.mission] + " | " + r.flight.planner + " | " + r.flight.map;
}

void writeSummary(const std::string& path, const MissionBench& b, const std::vector<FlightRow>& rows,
                  std::size_t planned, const std::string& command, bool interrupted) {
  std::ofstream out(path);
  out << "# " << b.name << " (kind: mission)\n\n"
      << "Command: `" << command << "`  \nMachine: " << bench::hostName() << ", " << bench::cpuDescription()
      << "  \nFlights: " << rows.size() << " of " << planned
      << (interrupted || rows.size() < planned ? " (**incomplete**)" : "") << "\n\n"
      << "Success: goal reached with 0 collisions. Replan latency and planner time: p50 is the median of\n"
         "the flights' own p50s; p99 is the largest of the flights' own p99s (each flight's percentiles are\n"
         "over its own replans, so this is the worst flight's tail); flights without replans are left out.\n"
         "path_cost: mean ± sample std over the flights that reported one.\n\n"
      << "| mission | planner | map | flights | success | collisions | replans (mean) | replan latency ms "
         "p50 / "
         "p99 | planner time ms p50 / p99 | flight time s (mean) | path_cost mean ± std |\n"
      << "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  std::vector<std::string> order;
  std::map<std::string, std::vector<const FlightRow*>> groups;
  for (const FlightRow& r : rows) {
    const std::string k = groupKey(b, r);
    if (!groups.count(k)) order.push_back(k);
    groups[k].push_back(&r);
  }
  for (const std::string& k : order) {
    const auto& g = groups[k];
    std::size_t ok = 0;
    long long collisions = 0;
    std::vector<double> lat50, lat99, pt50, pt99, cost, replans, ftime;
    for (const FlightRow* r : g) {
      ok += r->success();
      collisions += std::max(0LL, r->collisions);
      if (std::isfinite(r->latency_p99)) {
        lat50.push_back(r->latency_p50);
        lat99.push_back(r->latency_p99);
        pt50.push_back(r->planner_p50);
        pt99.push_back(r->planner_p99);
      }
      if (r->replans >= 0) replans.push_back(static_cast<double>(r->replans));
      cost.push_back(r->path_cost);
      ftime.push_back(r->flight_time_s);
    }
    auto maxOf = [](const std::vector<double>& v) {
      double m = NAN;
      for (double d : v)
        if (std::isfinite(d) && !(d <= m)) m = d;
      return m;
    };
    double cm, cs, rm, rs, fm, fs_;
    meanStd(cost, cm, cs);
    meanStd(replans, rm, rs);
    meanStd(ftime, fm, fs_);
    const FlightRow& f = *g.front();
    out << "| " << b.mission_names[f.flight.mission] << " | " << f.flight.planner << " | " << f.flight.map
        << " | " << g.size() << " | " << ok << "/" << g.size() << " (" << bench::fmt(100.0 * ok / g.size(), 0)
        << " %) | " << collisions << " | " << bench::fmt(rm, 1) << " | "
        << bench::fmt(bench::quantile(lat50, 0.5), 1) << " / " << bench::fmt(maxOf(lat99), 1) << " | "
        << bench::fmt(bench::quantile(pt50, 0.5), 1) << " / " << bench::fmt(maxOf(pt99), 1) << " | "
        << bench::fmt(fm, 1) << " | " << bench::fmt(cm, 3) << " ± " << bench::fmt(cs, 3) << " |\n";
  }
  std::vector<double> all_cost;
  for (const FlightRow& r : rows) all_cost.push_back(r.path_cost);
  double am, as;
  meanStd(all_cost, am, as);
  out << "\nAll flights: path_cost " << bench::fmt(am, 3) << " ± " << bench::fmt(as, 3)
      << " (n = " << rows.size() << ").\n";
  std::vector<const FlightRow*> failed;
  for (const FlightRow& r : rows)
    if (!r.success()) failed.push_back(&r);
  if (!failed.empty()) {
    out << "\n## Failed flights\n\n| index | mission | planner | map | seed | reason |\n| ---: | --- | --- | "
           "--- | ---: | --- |\n";
    for (const FlightRow* r : failed)
      out << "| " << r->flight.index << " | " << b.mission_names[r->flight.mission] << " | "
          << r->flight.planner << " | " << r->flight.map << " | " << r->flight.seed << " | " << r->failure
          << " |\n";
  }
  out << "\nPer-flight outputs (summary.json, trajectory.csv, events.csv, flight.svg, fly.log): "
         "`runs/<index>/`.\n";
  if (!out) throw Error("cannot write " + path);
}

void writePlots(const std::string& dir, const MissionBench& b, const std::vector<FlightRow>& rows) {
  fs::create_directories(dir);
  std::vector<plots::Series> latency, cost;
  std::map<std::string, std::size_t> at;
  for (const FlightRow& r : rows) {
    const std::string k = b.planners.size() > 1 || b.maps.size() > 1 ? r.flight.planner + " / " + r.flight.map
                                                                     : b.mission_names[r.flight.mission];
    if (!at.count(k)) {
      at[k] = latency.size();
      latency.push_back({k, {}});
      cost.push_back({k, {}});
    }
    latency[at[k]].values.push_back(r.latency_p99);  // NaN (no replans) is skipped
    cost[at[k]].values.push_back(r.path_cost);
  }
  plots::boxStripPlot(b.name + ": replan latency p99 per flight", "latency (ms)", latency, false)
      .save(dir + "/replan_latency_p99.svg");
  plots::boxStripPlot(b.name + ": path_cost per flight", "path_cost (m)", cost, false)
      .save(dir + "/path_cost.svg");
}

int parseShard(const std::string& text, int& count) {
  const auto slash = text.find('/');
  int index = 0;
  try {
    std::size_t a = 0, c = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    index = std::stoi(text.substr(0, slash), &a);
    count = std::stoi(text.substr(slash + 1), &c);
    if (a != slash || c != text.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw ConfigError("--shard '" + text + "': expected I/N, e.g. 1/4");
  }
  if (count < 1 || index < 1 || index > count) throw ConfigError("--shard '" + text + "': need 1 <= I <= N");
  return index;
}

}  // namespace

int runMissionBench(const std::string& bench_file, const std::string& out_dir, const std::string& command,
                    const MissionBenchOptions& options) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);  // loading a registry checks its planners: quiet
  std::vector<Flight> all;
  const MissionBench b = loadMissionBench(bench_file, all);  // every name checked before any flight
  int shard_count = 1, shard_index = 1;
  if (!options.shard.empty()) shard_index = parseShard(options.shard, shard_count);
  std::vector<Flight> flights;
  for (const Flight& f : all)
    if (static_cast<int>(f.index % shard_count) == shard_index - 1) flights.push_back(f);
  const std::string out = out_dir.empty() ? "runs/" + b.name : out_dir;
  fs::create_directories(out);
  fs::remove_all(out + "/runs");  // flights of an earlier sweep must not mix with these
  std::cout << command << "\n";
  const int jobs = std::max(1, options.jobs);
  std::cerr << "mavplan bench: " << flights.size() << " flights"
            << (shard_count > 1 ? " (shard " + options.shard + " of " + std::to_string(all.size()) + ")" : "")
            << ", " << jobs << " job" << (jobs > 1 ? "s" : "") << " -> " << out << "\n";
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  if (jobs > cores)
    std::cerr << "mavplan bench: warning: --jobs " << jobs << " > " << cores
              << " cores: flights are real-time and timing-sensitive (replan latency, command rate)\n";
  bool interrupted = false;
  const std::vector<FlightRow> rows = flyAll(b, flights, out, jobs, interrupted);
  writeCsv(out + "/results.csv", b, rows);
  writeSummary(out + "/summary.md", b, rows, flights.size(), command, interrupted);
  writePlots(out + "/plots", b, rows);
  std::size_t ok = 0;
  for (const FlightRow& r : rows) ok += r.success();
  std::cout << "wrote " << out << "/{summary.md,results.csv,plots/,runs/} (" << rows.size() << " flights, "
            << ok << " succeeded" << (interrupted ? ", interrupted" : "") << ")\n";
  return interrupted ? 130 : 0;
}

}  // namespace mavplan::cli
