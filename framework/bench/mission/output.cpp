// kind: mission outputs from the flight rows (mission/records.hpp): results.csv,
// summary.md, plots/, and the rows' and manifest's JSON. Deterministic: equal rows and manifest
// give identical files, which is what makes `bench merge` of shards match an unsharded sweep.
#include "../common/common.hpp"
#include "records.hpp"

#include <mavplan/stats.hpp>
#include "../common/plots.hpp"

#include <mavplan/errors.hpp>

#include <mavplan/json_number.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace mavplan::bench::mission {

namespace fs = std::filesystem;

namespace {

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

void writeCsv(const std::string& path, const std::vector<FlightRow>& rows) {
  std::ofstream out(path);
  out << "index,mission,planner,map,seed,success,reached_goal,collisions,min_clearance_m,flight_time_s,"
         "distance_m,replans,replan_latency_p50_ms,replan_latency_p99_ms,replan_latency_max_ms,"
         "planner_time_p50_ms,planner_time_p99_ms,path_cost,exit_status,failure\n";
  for (const FlightRow& r : rows)
    out << r.index << "," << csvEscape(r.mission) << "," << csvEscape(r.planner) << "," << csvEscape(r.map)
        << "," << r.seed << "," << r.success() << "," << r.reached_goal << "," << csvInt(r.collisions) << ","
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

std::string groupKey(const FlightRow& r) { return r.mission + " | " + r.planner + " | " + r.map; }

void writeSummary(const std::string& path, const MissionManifest& b, const std::vector<FlightRow>& rows,
                  bool interrupted) {
  const std::size_t planned = b.planned;
  std::ofstream out(path);
  out << "# " << b.bench_name << " (kind: mission)\n\n"
      << "Command: `" << b.command << "`  \nMachine: " << b.host << ", " << b.cpu
      << "  \nFlights: " << rows.size() << " of " << planned
      << (b.shard_count > 1
              ? " (shard " + std::to_string(b.shard_index) + "/" + std::to_string(b.shard_count) + " of " +
                    std::to_string(b.total_flights) + " flights: **incomplete** sweep)"
              : "")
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
    const std::string k = groupKey(r);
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
    out << "| " << f.mission << " | " << f.planner << " | " << f.map << " | " << g.size() << " | " << ok
        << "/" << g.size() << " (" << bench::fmt(100.0 * ok / g.size(), 0) << " %) | " << collisions << " | "
        << bench::fmt(rm, 1) << " | " << bench::fmt(mavplan::quantile(lat50, 0.5), 1) << " / "
        << bench::fmt(maxOf(lat99), 1) << " | " << bench::fmt(mavplan::quantile(pt50, 0.5), 1) << " / "
        << bench::fmt(maxOf(pt99), 1) << " | " << bench::fmt(fm, 1) << " | " << bench::fmt(cm, 3) << " ± "
        << bench::fmt(cs, 3) << " |\n";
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
      out << "| " << r->index << " | " << r->mission << " | " << r->planner << " | " << r->map << " | "
          << r->seed << " | " << r->failure << " |\n";
  }
  out << "\nPer-flight outputs (summary.json, trajectory.csv, events.csv, flight.svg, fly.log): "
         "`runs/<index>/`.\n";
  if (!out) throw Error("cannot write " + path);
}

void writePlots(const std::string& dir, const MissionManifest& b, const std::vector<FlightRow>& rows) {
  fs::create_directories(dir);
  std::vector<plots::Series> latency, cost;
  std::map<std::string, std::size_t> at;
  for (const FlightRow& r : rows) {
    const std::string k = b.compares ? r.planner + " / " + r.map : r.mission;
    if (!at.count(k)) {
      at[k] = latency.size();
      latency.push_back({k, {}});
      cost.push_back({k, {}});
    }
    latency[at[k]].values.push_back(r.latency_p99);  // NaN (no replans) is skipped
    cost[at[k]].values.push_back(r.path_cost);
  }
  plots::boxStripPlot(b.bench_name + ": replan latency p99 per flight", "latency (ms)", latency, false)
      .save(dir + "/replan_latency_p99.svg");
  plots::boxStripPlot(b.bench_name + ": path_cost per flight", "path_cost (m)", cost, false)
      .save(dir + "/path_cost.svg");
}

double numberAt(const nlohmann::json& j, const char* key) { return numberFromJson(j.at(key)); }

}  // namespace

std::string rowToJson(const FlightRow& r) {
  const nlohmann::json j = {{"index", r.index},
                            {"mission", r.mission},
                            {"seed", r.seed},
                            {"planner", r.planner},
                            {"map", r.map},
                            {"reached_goal", r.reached_goal},
                            {"collisions", r.collisions},
                            {"min_clearance_m", jsonNumber(r.min_clearance_m)},
                            {"flight_time_s", jsonNumber(r.flight_time_s)},
                            {"distance_m", jsonNumber(r.distance_m)},
                            {"replans", r.replans},
                            {"replan_latency_p50_ms", jsonNumber(r.latency_p50)},
                            {"replan_latency_p99_ms", jsonNumber(r.latency_p99)},
                            {"replan_latency_max_ms", jsonNumber(r.latency_max)},
                            {"planner_time_p50_ms", jsonNumber(r.planner_p50)},
                            {"planner_time_p99_ms", jsonNumber(r.planner_p99)},
                            {"path_cost", jsonNumber(r.path_cost)},
                            {"exit_status", r.exit_status},
                            {"failure", r.failure}};
  return j.dump();
}

FlightRow rowFromJson(const std::string& text, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    FlightRow r;
    r.index = j.at("index");
    r.mission = j.at("mission");
    r.seed = j.at("seed");
    r.planner = j.at("planner");
    r.map = j.at("map");
    r.reached_goal = j.at("reached_goal");
    r.collisions = j.at("collisions");
    r.min_clearance_m = numberAt(j, "min_clearance_m");
    r.flight_time_s = numberAt(j, "flight_time_s");
    r.distance_m = numberAt(j, "distance_m");
    r.replans = j.at("replans");
    r.latency_p50 = numberAt(j, "replan_latency_p50_ms");
    r.latency_p99 = numberAt(j, "replan_latency_p99_ms");
    r.latency_max = numberAt(j, "replan_latency_max_ms");
    r.planner_p50 = numberAt(j, "planner_time_p50_ms");
    r.planner_p99 = numberAt(j, "planner_time_p99_ms");
    r.path_cost = numberAt(j, "path_cost");
    r.exit_status = j.at("exit_status");
    r.failure = j.at("failure");
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not a mission bench flight row: " + e.what());
  }
}

std::string manifestToJson(const MissionManifest& m) {
  nlohmann::json j;
  writeManifestHeader(j, m);
  j["total_flights"] = m.total_flights;
  j["planned"] = m.planned;
  j["compares"] = m.compares;
  return j.dump(2);
}

MissionManifest manifestFromJson(const std::string& text, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.value("kind", std::string()) != "mission") throw Error(where + ": not a kind: mission manifest");
    MissionManifest m;
    static_cast<ManifestHeader&>(m) = readManifestHeader(j);
    m.total_flights = j.at("total_flights");
    m.planned = j.at("planned");
    m.compares = j.at("compares");
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not a mission bench manifest: " + e.what());
  }
}

void writeMissionOutputs(const std::string& dir, const MissionManifest& m, const std::vector<FlightRow>& rows,
                         bool interrupted) {
  fs::create_directories(dir);
  writeCsv(dir + "/results.csv", rows);
  writeSummary(dir + "/summary.md", m, rows, interrupted);
  writePlots(dir + "/plots", m, rows);
}

}  // namespace mavplan::bench::mission
