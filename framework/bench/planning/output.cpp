// The manifest (what the outputs need besides the runs), results.csv, and writeOutputs().
#include "planning.hpp"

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

namespace mavplan::bench::planning {

namespace fs = std::filesystem;

Manifest makeManifest(const BenchSpec& spec) {
  Manifest m;
  static_cast<ManifestHeader&>(m) =
      ManifestHeader::startingNow("planning", spec.name, spec.file, spec.fingerprint, "");
  m.seed = spec.seed;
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
  writeManifestHeader(j, m);
  j["seed"] = m.seed;
  j["total_runs"] = m.total_runs;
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
    static_cast<ManifestHeader&>(m) = readManifestHeader(j);
    m.seed = j.at("seed");
    m.total_runs = j.at("total_runs");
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

}  // namespace mavplan::bench::planning
