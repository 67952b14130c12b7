// OMPL benchmark logs, in the grammar of OMPL 1.5.2's Benchmark::saveResultsToStream, so
// `ompl_benchmark_statistics` (and Planner Arena) read them. One log per (experiment, problem):
// an OMPL experiment is one planning problem, and Planner Arena compares planners within one.
//
// Written here rather than by ompl::tools::Benchmark because every run is its own process (for
// per-run seeds, memory caps and crash isolation), which Benchmark, running all planners in one
// process, cannot do; its log is plain text, so the records are rendered in the same grammar.
// Progress ("best cost REAL", "time REAL") is recorded at each improvement rather than sampled.
#include "planning.hpp"

#include <ompl/base/PlannerStatus.h>
#include <ompl/config.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace mavplan::bench::planning {

namespace fs = std::filesystem;

namespace {

// Values may not contain "; " (the run separator) nor newlines; strings keep their words.
std::string clean(std::string s) {
  for (char& c : s)
    if (c == ';' || c == '\n' || c == '\r' || c == ',') c = ' ';
  return s;
}

std::string real(double v) {
  if (std::isnan(v)) return "nan";  // the statistics script stores nan as NULL
  if (std::isinf(v)) return "inf";
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

int statusIndex(const std::string& status) {
  using S = ompl::base::PlannerStatus;
  for (int i = 0; i < S::TYPE_COUNT; ++i)
    if (S(static_cast<S::StatusType>(i)).asString() == status) return i;
  return S::CRASH;
}

std::map<std::string, std::string> runProperties(const RunRecord& r) {
  return {
      {"approximate solution BOOLEAN", r.approximate ? "1" : "0"},
      {"best cost REAL", real(r.best_cost)},
      {"failure STRING", clean(r.failure)},
      {"max deviation REAL", real(r.max_deviation_m)},
      {"mean deviation REAL", real(r.mean_deviation_m)},
      {"memory REAL", real(r.memory_mb)},
      {"min clearance REAL", real(r.min_clearance_m)},
      {"path cost REAL", real(r.path_cost)},
      {"run index INTEGER", std::to_string(r.index)},
      {"run seed INTEGER", std::to_string(r.seed)},
      {"sampler samples INTEGER", std::to_string(r.sampler_samples)},
      {"smoothed length REAL", real(r.smoothed_length_m)},
      {"solution length REAL", real(r.length_m)},
      {"solved BOOLEAN", r.solved ? "1" : "0"},
      {"status ENUM", std::to_string(statusIndex(r.status))},
      {"time REAL", real(r.time_s)},
  };
}

}  // namespace

std::vector<std::string> writeOmplLogs(const std::string& dir, const Manifest& m,
                                       const std::vector<RunRecord>& records) {
  const std::string log_dir = dir + "/ompl";
  fs::remove_all(log_dir);  // stale logs of an earlier sweep would be read with these
  fs::create_directories(log_dir);
  std::vector<std::string> written;
  for (const ExperimentInfo& e : m.experiments) {
    const bool budget = e.rule == "time_budget";
    for (std::size_t p = 0; p < e.problems.size(); ++p) {
      const std::string& problem = e.problems[p];
      const std::string file = log_dir + "/" + e.name + "__" + problem + ".log";
      std::ofstream out(file);
      // Debian's config.h leaves OMPL_VERSION empty; the numeric macros are right.
      out << "OMPL version " << OMPL_MAJOR_VERSION << "." << OMPL_MINOR_VERSION << "." << OMPL_PATCH_VERSION
          << "\n";
      out << "Experiment " << e.name << "/" << problem << "\n";
      out << "5 experiment properties\n";
      out << "bench_seed INTEGER = " << m.seed << "\n";
      out << "termination STRING = " << e.rule << "\n";
      out << "problem STRING = " << clean(problem) << "\n";
      out << "source STRING = " << clean(e.problem_sources[p]) << "\n";
      out << "fingerprint STRING = " << m.fingerprint << "\n";
      out << "Running on " << m.host << "\n";
      out << "Starting at " << m.started_at << "\n";
      out << "<<<|\nmavplan bench " << m.bench_file << "\nproblem " << e.problem_sources[p] << "\n|>>>\n";
      out << "<<<|\n" << m.cpu << "\n|>>>\n";
      out << m.seed << " is the random seed\n";
      out << e.time_limit_s << " seconds per run\n";
      out << (e.memory_limit_mb > 0 ? e.memory_limit_mb : 0.0) << " MB per run\n";
      out << e.runs << " runs per planner\n";
      out << m.wall_s << " seconds spent to collect the data\n";
      out << "1 enum type\nstatus";
      for (int i = 0; i < ompl::base::PlannerStatus::TYPE_COUNT; ++i)
        out << '|'
            << ompl::base::PlannerStatus(static_cast<ompl::base::PlannerStatus::StatusType>(i)).asString();
      out << "\n" << e.planners.size() << " planners\n";
      for (std::size_t q = 0; q < e.planners.size(); ++q) {
        std::vector<const RunRecord*> runs;
        for (const auto& r : records)
          if (r.experiment == e.name && r.problem == problem && r.planner == e.planners[q])
            runs.push_back(&r);
        out << e.planners[q] << "\n";
        std::vector<std::string> settings;
        std::istringstream lines(e.planner_settings[q]);
        for (std::string line; std::getline(lines, line);) settings.push_back(clean(line));
        out << settings.size() << " common properties\n";
        for (const auto& s : settings) out << s << "\n";
        const auto names = runProperties(RunRecord{});
        out << names.size() << " properties for each run\n";
        for (const auto& [name, value] : names) out << name << "\n";
        out << runs.size() << " runs\n";
        for (const RunRecord* r : runs) {
          for (const auto& [name, value] : runProperties(*r)) out << value << "; ";
          out << "\n";
        }
        if (budget) {
          out << "2 progress properties for each run\nbest cost REAL\ntime REAL\n"
              << runs.size() << " runs\n";
          for (const RunRecord* r : runs) {
            for (const auto& [t, c] : r->progress) out << real(c) << "," << real(t) << ",;";
            out << "\n";
          }
        }
        out << ".\n";
      }
      written.push_back(file);
    }
  }
  return written;
}

}  // namespace mavplan::bench::planning
