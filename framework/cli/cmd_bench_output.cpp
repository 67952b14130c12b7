// The manifest (what the outputs need besides the runs), results.csv, and writeOutputs().
#include "cmd_bench.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace mavplan::cli::bench {

namespace fs = std::filesystem;

double quantile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::string fmt(double v, int precision) {
  if (std::isnan(v)) return "–";
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v;
  return out.str();
}

std::string hostName() {
  char name[256] = {};
  return gethostname(name, sizeof(name) - 1) == 0 && name[0] ? std::string(name) : std::string("UNKNOWN");
}

std::string cpuDescription() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores";
}

void parseShard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    index = std::stoi(text.substr(0, slash), &a);
    count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw ConfigError("--shard '" + text + "': expected I/N, e.g. 1/4");
  }
  if (count < 1 || index < 1 || index > count) throw ConfigError("--shard '" + text + "': need 1 <= I <= N");
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": file not found");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

std::string textFingerprint(const std::vector<std::string>& parts) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& part : parts)
    for (unsigned char c : part) h = (h ^ c) * 1099511628211ull;
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

Manifest makeManifest(const BenchSpec& spec) {
  Manifest m;
  m.bench_name = spec.name;
  m.bench_file = spec.file;
  m.fingerprint = spec.fingerprint;
  m.seed = spec.seed;
  m.host = hostName();
  m.cpu = cpuDescription();
  const std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", std::gmtime(&now));
  m.started_at = buf;
  const PlannerRegistry registry = PlannerRegistry::fromFile(spec.planners_file);
  for (const Experiment& e : spec.experiments) {
    ExperimentInfo x;
    x.name = e.name;
    x.planners = e.planners;
    x.reference = e.reference;
    for (const auto& p : e.problems) {
      x.problems.push_back(p.name);
      x.problem_sources.push_back(p.source);
    }
    x.runs = e.runs;
    x.rule = ruleName(e.rule);
    x.time_limit_s = e.time_limit_s;
    x.memory_limit_mb = e.memory_limit_mb;
    for (const auto& id : e.planners) {
      const PlannerInstance& inst = registry.planner(id);
      x.planner_types.push_back(inst.type);
      std::string settings = "type = " + inst.type +
                             "\nsampler = " + (inst.sampler_id.empty() ? "default" : inst.sampler_id) +
                             "\nsmooth = " + toString(inst.smoothing);
      for (const auto& [k, v] : inst.params) settings += "\n" + k + " = " + v;
      x.planner_settings.push_back(settings);
    }
    m.total_runs += static_cast<std::size_t>(e.runs) * e.problems.size() * e.planners.size();
    m.experiments.push_back(std::move(x));
  }
  return m;
}

std::string manifestToJson(const Manifest& m) {
  nlohmann::json j;
  j["bench_name"] = m.bench_name;
  j["bench_file"] = m.bench_file;
  j["fingerprint"] = m.fingerprint;
  j["command"] = m.command;
  j["host"] = m.host;
  j["cpu"] = m.cpu;
  j["started_at"] = m.started_at;
  j["seed"] = m.seed;
  j["total_runs"] = m.total_runs;
  j["shard"] = {m.shard_index, m.shard_count};
  j["wall_s"] = m.wall_s;
  for (const auto& e : m.experiments)
    j["experiments"].push_back({{"name", e.name},
                                {"planners", e.planners},
                                {"planner_types", e.planner_types},
                                {"planner_settings", e.planner_settings},
                                {"reference", e.reference},
                                {"problems", e.problems},
                                {"problem_sources", e.problem_sources},
                                {"runs", e.runs},
                                {"rule", e.rule},
                                {"time_limit_s", e.time_limit_s},
                                {"memory_limit_mb", e.memory_limit_mb}});
  return j.dump(2);
}

Manifest manifestFromJson(const std::string& text, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    Manifest m;
    m.bench_name = j.at("bench_name");
    m.bench_file = j.at("bench_file");
    m.fingerprint = j.at("fingerprint");
    m.command = j.at("command");
    m.host = j.at("host");
    m.cpu = j.at("cpu");
    m.started_at = j.at("started_at");
    m.seed = j.at("seed");
    m.total_runs = j.at("total_runs");
    m.shard_index = j.at("shard").at(0);
    m.shard_count = j.at("shard").at(1);
    m.wall_s = j.at("wall_s");
    for (const auto& e : j.at("experiments")) {
      ExperimentInfo x;
      x.name = e.at("name");
      x.planners = e.at("planners").get<std::vector<std::string>>();
      x.planner_types = e.at("planner_types").get<std::vector<std::string>>();
      x.planner_settings = e.at("planner_settings").get<std::vector<std::string>>();
      x.reference = e.at("reference");
      x.problems = e.at("problems").get<std::vector<std::string>>();
      x.problem_sources = e.at("problem_sources").get<std::vector<std::string>>();
      x.runs = e.at("runs");
      x.rule = e.at("rule");
      x.time_limit_s = e.at("time_limit_s");
      x.memory_limit_mb = e.at("memory_limit_mb");
      m.experiments.push_back(std::move(x));
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not a bench manifest: " + e.what());
  }
}

namespace {

std::string csvEscape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csvNum(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream out;
  out << std::setprecision(10) << v;
  return out.str();
}

}  // namespace

void writeCsv(const std::string& path, const std::vector<RunRecord>& records) {
  std::ofstream out(path);
  out << "index,experiment,problem,world,planner,type,run,seed,solved,approximate,status,failure,time_s,"
         "memory_mb,"
         "length_m,smoothed_length_m,best_cost,path_cost,min_clearance_m,mean_deviation_m,max_deviation_m,"
         "smoothing,sampler,sampler_samples,improvements\n";
  for (const auto& r : records)
    out << r.index << "," << csvEscape(r.experiment) << "," << csvEscape(r.problem) << ","
        << csvEscape(r.world) << "," << csvEscape(r.planner) << "," << csvEscape(r.planner_type) << ","
        << r.run << "," << r.seed << "," << r.solved << "," << r.approximate << "," << csvEscape(r.status)
        << "," << csvEscape(r.failure) << "," << csvNum(r.time_s) << "," << csvNum(r.memory_mb) << ","
        << csvNum(r.length_m) << "," << csvNum(r.smoothed_length_m) << "," << csvNum(r.best_cost) << ","
        << csvNum(r.path_cost) << "," << csvNum(r.min_clearance_m) << "," << csvNum(r.mean_deviation_m) << ","
        << csvNum(r.max_deviation_m) << "," << r.smoothing << "," << r.sampler << "," << r.sampler_samples
        << "," << r.progress.size() << "\n";
}

void writeOutputs(const std::string& dir, const Manifest& manifest, const std::vector<RunRecord>& records,
                  bool complete) {
  fs::create_directories(dir);
  std::ofstream(dir + "/manifest.json") << manifestToJson(manifest) << "\n";
  writeCsv(dir + "/results.csv", records);
  writeOmplLogs(dir, manifest, records);
  writePlots(dir, manifest, records);
  writeSummary(dir + "/summary.md", manifest, records, complete);
}

}  // namespace mavplan::cli::bench
