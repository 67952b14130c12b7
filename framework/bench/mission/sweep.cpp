// `mavplan bench` kind: mission. Every flight is a child `mavplan fly` process on the shared
// process pool (common/process_pool.hpp) writing runs/<index>/summary.json: OMPL takes its seed once
// per process, so a child per flight is what makes `--seed` reproduce a flight, and a crash or
// hang costs only that flight. Each finished flight's row is kept as runs/<index>/row.json
// (mission/records.hpp): the outputs, shards and `bench merge` are all made from those.
#include "sweep.hpp"

#include "../common/common.hpp"
#include "../common/process_pool.hpp"
#include "records.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/executive/mission.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/registry.hpp>

#include <ompl/util/Console.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

namespace mavplan::bench::mission {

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
  bool lock_step = false;  // fly --lock-step: replayable flights, as fast as the machine allows
  double timeout_s = 600.0;
};

struct Flight {
  std::size_t index = 0;
  std::size_t mission = 0;
  std::uint64_t seed = 0;
  std::string planner, map;  // resolved (never empty)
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
  root.allowOnly(
      {"name", "kind", "missions", "seeds", "planners", "maps", "speed", "lock_step", "timeout_s"});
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
  b.lock_step = root.getBool("lock_step", false);
  if (b.lock_step && b.speed)
    throw ConfigError(root.required("speed").where() +
                      ": speed and lock_step exclude each other (a lock-step "
                      "flight runs on simulated time, as fast as the machine allows)");
  b.timeout_s = root.getDouble("timeout_s", 600.0, 1.0, 1e6);

  const auto catalog = std::make_shared<const PluginCatalog>();  // one for every mission of the bench
  for (const std::string& type : b.maps) {
    const auto known = catalog->types(PluginKind::Map);
    if (std::find(known.begin(), known.end(), type) == known.end())
      throw ConfigError(root.required("maps").where() + ": unknown map type '" + type +
                        "' (known: " + joined(known) + ")");
  }
  std::map<std::string, PlannerRegistry> registries;  // by registry file
  for (std::size_t mi = 0; mi < b.missions.size(); ++mi) {
    if (!fs::exists(b.missions[mi]))
      throw ConfigError(missions.elements()[mi].where() + ": mission file not found: " + b.missions[mi]);
    const executive::MissionSpec spec = executive::loadMission(b.missions[mi], catalog);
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

double num(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : NAN;
}
double num(const nlohmann::json& j, const char* key, const char* sub) {
  return j.contains(key) && j[key].is_object() ? num(j[key], sub) : NAN;
}

// The row of a flight whose process ended: from its summary.json when fly finished (0: goal
// without collision, 1: not), else why the process failed.
FlightRow collect(const MissionBench& b, const Flight& f, const std::string& dir,
                  const bench::ProcessEnd& end, const bench::ProcessTask& task) {
  FlightRow row;
  row.index = f.index;
  row.mission = b.mission_names[f.mission];
  row.seed = f.seed;
  row.planner = f.planner;
  row.map = f.map;
  row.exit_status = end.exitCode();
  std::ifstream in(dir + "/summary.json");
  if (end.exited() && (row.exit_status == 0 || row.exit_status == 1) && in) {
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
  row.failure = bench::describeFailure(end, task);
  return row;
}

std::vector<FlightRow> flyAll(const MissionBench& b, const std::vector<Flight>& flights,
                              const std::string& out, int jobs, bool& interrupted) {
  const std::string exe = bench::selfExe();
  auto dirOf = [&](std::size_t i) { return out + "/runs/" + std::to_string(flights[i].index); };
  std::vector<bench::ProcessTask> tasks;
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const Flight& f = flights[i];
    bench::ProcessTask t;
    t.argv = {exe,
              "fly",
              b.missions[f.mission],
              "--out",
              dirOf(i),
              "--seed",
              std::to_string(f.seed),
              "--planner",
              f.planner,
              "--map",
              f.map,
              "--quiet"};
    if (b.speed) t.argv.insert(t.argv.end(), {"--speed", bench::fmt(*b.speed, 6)});
    if (b.lock_step) t.argv.push_back("--lock-step");
    t.log_path = dirOf(i) + "/fly.log";
    t.timeout_s = b.timeout_s;
    tasks.push_back(std::move(t));
  }
  std::vector<FlightRow> rows;
  bench::ProcessPoolHooks hooks;
  hooks.prepare = [&](std::size_t i) {
    fs::remove_all(dirOf(i));
    fs::create_directories(dirOf(i));
  };
  hooks.finished = [&](std::size_t i, const bench::ProcessEnd& end, std::string& note) {
    FlightRow row = collect(b, flights[i], dirOf(i), end, tasks[i]);
    std::ofstream(dirOf(i) + "/row.json") << rowToJson(row) << "\n";
    note = row.mission + " " + row.planner + " seed " + std::to_string(row.seed) + ": " +
           (row.success() ? "ok" : row.failure);
    const bool ok = row.success();
    rows.push_back(std::move(row));
    return ok;
  };
  // fly writes summary.json last but for its plots: a flight that has one is only finishing.
  hooks.has_result = [&](std::size_t i) { return fs::exists(dirOf(i) + "/summary.json"); };
  hooks.discard = [&](std::size_t i) { fs::remove_all(dirOf(i)); };  // cut short: dropped
  bench::ProcessPoolOptions po;
  po.jobs = jobs;
  interrupted = bench::runProcessPool(tasks, hooks, po);
  std::sort(rows.begin(), rows.end(),
            [](const FlightRow& a, const FlightRow& c) { return a.index < c.index; });
  return rows;
}

// Shards must come from the same bench file and missions: a hash of their text.
std::string fingerprintOf(const MissionBench& b) {
  std::vector<std::string> parts{bench::readText(b.file)};
  for (const std::string& m : b.missions) parts.push_back("|mission=" + bench::readText(m));
  return bench::textFingerprint(parts);
}

}  // namespace

MissionBenchShape missionBenchShape(const std::string& bench_file) {
  std::vector<Flight> flights;
  const MissionBench b = loadMissionBench(bench_file, flights);
  return {b.name, flights.size(), b.timeout_s};
}

int runMissionBench(const std::string& bench_file, const std::string& out_dir, const std::string& command,
                    const MissionBenchOptions& options) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);  // loading a registry checks its planners: quiet
  std::vector<Flight> all;
  const MissionBench b = loadMissionBench(bench_file, all);  // every name checked before any flight
  int shard_count = 1, shard_index = 1;
  if (!options.shard.empty()) bench::parseShard(options.shard, shard_index, shard_count);
  std::vector<Flight> flights;
  for (const Flight& f : all)
    if (inShard(f.index, shard_index, shard_count)) flights.push_back(f);
  const std::string out = out_dir.empty() ? "runs/" + b.name : out_dir;
  fs::create_directories(out);
  fs::remove_all(out + "/runs");  // flights of an earlier sweep must not mix with these
  MissionManifest m;
  static_cast<ManifestHeader&>(m) =
      ManifestHeader::startingNow("mission", b.name, b.file, fingerprintOf(b), command);
  m.total_flights = all.size();
  m.planned = flights.size();
  m.shard_index = shard_index;
  m.shard_count = shard_count;
  m.compares = b.planners.size() > 1 || b.maps.size() > 1;
  std::ofstream(out + "/manifest.json") << manifestToJson(m) << "\n";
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
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<FlightRow> rows = flyAll(b, flights, out, jobs, interrupted);
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream(out + "/manifest.json") << manifestToJson(m) << "\n";
  writeMissionOutputs(out, m, rows, interrupted);
  std::size_t ok = 0;
  for (const FlightRow& r : rows) ok += r.success();
  std::cout << "wrote " << out << "/{summary.md,results.csv,plots/,runs/} (" << rows.size() << " flights, "
            << ok << " succeeded" << (interrupted ? ", interrupted" : "") << ")\n";
  return interrupted ? 130 : 0;
}

int runMissionMerge(const std::vector<std::string>& dirs, const std::string& out,
                    const std::string& command) {
  std::optional<MissionManifest> merged;
  std::map<std::size_t, std::pair<FlightRow, std::string>> rows;  // index -> row, its flight's dir
  double wall = 0.0;
  for (const std::string& dir : dirs) {
    const std::string mpath = dir + "/manifest.json";
    const MissionManifest m = manifestFromJson(bench::readText(mpath), mpath);
    if (!merged)
      merged = m;
    else if (m.fingerprint != merged->fingerprint || m.total_flights != merged->total_flights)
      throw ConfigError(mpath +
                        ": not a shard of the same mission sweep (bench file or missions differ from " +
                        dirs.front() + ")");
    merged->started_at = std::min(merged->started_at, m.started_at);
    wall += m.wall_s;
    if (!fs::is_directory(dir + "/runs")) continue;
    for (const auto& entry : fs::directory_iterator(dir + "/runs")) {
      const std::string rpath = entry.path().string() + "/row.json";
      if (!fs::exists(rpath)) continue;  // cut short by Ctrl-C or a hard kill: not a finished flight
      FlightRow r = rowFromJson(bench::readText(rpath), rpath);
      const auto it = rows.find(r.index);
      if (it != rows.end()) {
        const FlightRow& o = it->second.first;
        if (o.mission != r.mission || o.seed != r.seed || o.planner != r.planner || o.map != r.map)
          throw ConfigError(rpath + ": flight " + std::to_string(r.index) +
                            " differs from the same flight in another shard");
        continue;  // the same flight in two directories: the first one's
      }
      rows.emplace(r.index, std::make_pair(std::move(r), entry.path().string()));
    }
  }
  merged->shard_index = merged->shard_count = 1;
  merged->planned = merged->total_flights;
  merged->wall_s = wall;
  merged->command = command;
  fs::create_directories(out + "/runs");
  std::vector<FlightRow> list;
  for (auto& [index, entry] : rows) {
    const fs::path target = out + "/runs/" + std::to_string(index);
    std::error_code ec;
    if (!fs::equivalent(entry.second, target, ec)) {  // merging into one of the inputs: already there
      fs::remove_all(target);
      fs::copy(entry.second, target, fs::copy_options::recursive);
    }
    list.push_back(entry.first);
  }
  std::ofstream(out + "/manifest.json") << manifestToJson(*merged) << "\n";
  const bool complete = list.size() == merged->total_flights;
  writeMissionOutputs(out, *merged, list, false);
  std::cout << "merged " << list.size() << " of " << merged->total_flights << " flights from " << dirs.size()
            << " directories into " << out << (complete ? "" : " (incomplete)") << "\n";
  return complete ? 0 : 1;
}

}  // namespace mavplan::bench::mission
