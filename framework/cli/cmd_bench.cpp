// `mavplan bench`: comparative planning runs (planners x problems x runs) with a CSV of every
// run and a Markdown summary. The paper's Table 1 is config/bench/table1.yaml.
#include "commands.hpp"

#include <mavplan/config.hpp>
#include <mavplan/planning.hpp>

#include <ompl/util/Console.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace mavplan::cli {

namespace fs = std::filesystem;

namespace {

struct BenchOptions {
  std::string file;
  std::string out;
  int runs = 0;  // 0: the file's
  std::uint64_t seed = 1;
  bool seed_given = false;
};

struct BenchSpec {
  std::string name;
  std::string planners_file;
  std::vector<std::string> planners;
  std::string reference;
  std::vector<std::string> problem_files;
  int runs = 10;
  double time_limit_s = 1.0;
  std::uint64_t seed = 1;
};

struct RunRow {
  std::string problem, planner;
  int run = 0;
  PlanResult result;
};

std::atomic<bool> interrupted{false};
extern "C" void onInterrupt(int) { interrupted = true; }

// Problems: file paths or simple globs ("worlds/table1_boxes_*.yaml"), relative to the file.
std::vector<std::string> expandProblems(const ConfigNode& list) {
  std::vector<std::string> out;
  for (const ConfigNode& item : list.elements()) {
    const std::string path = item.resolvePath(item.asString());
    const fs::path p(path);
    const std::string name = p.filename().string();
    const auto star = name.find('*');
    if (star == std::string::npos) {
      out.push_back(path);
      continue;
    }
    std::vector<std::string> matches;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(p.parent_path(), ec)) {
      const std::string f = e.path().filename().string();
      if (f.size() >= name.size() - 1 && f.compare(0, star, name, 0, star) == 0 &&
          f.compare(f.size() - (name.size() - star - 1), std::string::npos, name, star + 1) == 0)
        matches.push_back(e.path().string());
    }
    if (matches.empty()) item.fail("no file matches '" + path + "'");
    std::sort(matches.begin(), matches.end());
    out.insert(out.end(), matches.begin(), matches.end());
  }
  return out;
}

BenchSpec loadSpec(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly(
      {"name", "kind", "planners_file", "planners", "reference", "problems", "runs", "time_limit_s", "seed"});
  BenchSpec spec;
  spec.name = root.getString("name", fs::path(path).stem().string());
  if (auto kind = root.optional("kind")) kind->asChoice({"planning"});
  spec.planners_file = root.has("planners_file") ? root.resolvePath(root.required("planners_file").asString())
                                                 : PlannerRegistry::defaultFile();
  for (const auto& p : root.required("planners").elements()) spec.planners.push_back(p.asString());
  if (spec.planners.empty()) root.required("planners").fail("list at least one planner id");
  spec.reference = root.getString("reference", spec.planners.front());
  if (std::find(spec.planners.begin(), spec.planners.end(), spec.reference) == spec.planners.end())
    root.required("reference").fail("reference '" + spec.reference + "' is not one of the planners");
  spec.problem_files = expandProblems(root.required("problems"));
  spec.runs = static_cast<int>(root.getInt("runs", 10, 1, 1000000));
  spec.time_limit_s = root.getDouble("time_limit_s", 1.0, 1e-3, 3600.0);
  spec.seed = static_cast<std::uint64_t>(root.getInt("seed", 1, 0, ConfigNode::kIntMax));
  return spec;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::string csvEscape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void writeCsv(const std::string& path, const std::vector<RunRow>& rows) {
  std::ofstream out(path);
  out << "problem,planner,type,run,solved,status,time_s,length_m,smoothed_length_m,smoothing,path_cost,"
         "min_clearance_m,mean_deviation_m,max_deviation_m,waypoints,sampler,sampler_samples\n";
  out << std::setprecision(9);
  for (const auto& r : rows) {
    const PlanResult& p = r.result;
    out << csvEscape(r.problem) << "," << r.planner << "," << p.planner_type << "," << r.run << ","
        << p.solved << "," << csvEscape(p.status) << "," << p.time_s << "," << p.length_m << ","
        << p.metrics.smoothed_length_m << "," << p.metrics.smoothing << "," << p.metrics.path_cost << ","
        << p.metrics.min_clearance_m << "," << p.metrics.mean_deviation_m << "," << p.metrics.max_deviation_m
        << "," << p.waypoints.size() << "," << p.sampler_id << "," << p.sampler_samples << "\n";
  }
}

std::string fmt(double v, int precision = 3) {
  if (std::isnan(v)) return "–";
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v;
  return out.str();
}

void writeSummary(const std::string& path, const BenchSpec& spec, const std::vector<RunRow>& rows,
                  const std::string& command, double wall_s, bool complete) {
  // Reference smoothed length per problem: the reference planner's median over its solved runs.
  std::map<std::string, std::vector<double>> ref_lengths;
  for (const auto& r : rows)
    if (r.planner == spec.reference && r.result.solved)
      ref_lengths[r.problem].push_back(r.result.metrics.smoothed_length_m);
  std::map<std::string, double> ref_median;
  for (auto& [problem, v] : ref_lengths) ref_median[problem] = quantile(v, 0.5);

  std::ofstream out(path);
  out << "# " << spec.name << "\n\n";
  out << "Command: `" << command << "`  \n";
  out << "Runs: " << rows.size() << (complete ? "" : " (interrupted: partial results)") << " in "
      << fmt(wall_s, 1) << " s; " << spec.problem_files.size() << " problems x " << spec.planners.size()
      << " planners x " << spec.runs << " runs; time limit " << spec.time_limit_s << " s; seed " << spec.seed
      << ".  \n";
  out << "Time: wall time inside `Planner::solve` to the first exact solution (or to the limit), over solved "
         "runs. "
         "Length ratio: smoothed length / the reference planner's (`"
      << spec.reference << "`) median smoothed length on the same problem. Medians over all solved runs.\n\n";
  out << "| planner | success | median time (ms) | p90 time (ms) | median time / " << spec.reference
      << " | smoothed length / " << spec.reference << " | path_cost | min clearance (m) |\n";
  out << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::map<std::string, double> median_time;
  for (const auto& planner : spec.planners) {
    std::vector<double> t;
    for (const auto& r : rows)
      if (r.planner == planner && r.result.solved) t.push_back(r.result.time_s * 1e3);
    median_time[planner] = quantile(t, 0.5);
  }
  for (const auto& planner : spec.planners) {
    std::vector<double> t, ratio, cost, clearance;
    int total = 0, solved = 0;
    for (const auto& r : rows) {
      if (r.planner != planner) continue;
      ++total;
      if (!r.result.solved) continue;
      ++solved;
      t.push_back(r.result.time_s * 1e3);
      cost.push_back(r.result.metrics.path_cost);
      clearance.push_back(r.result.metrics.min_clearance_m);
      if (auto it = ref_median.find(r.problem); it != ref_median.end() && it->second > 0)
        ratio.push_back(r.result.metrics.smoothed_length_m / it->second);
    }
    out << "| " << planner << " | " << fmt(total ? 100.0 * solved / total : std::nan(""), 1) << " % ("
        << solved << "/" << total << ") | " << fmt(quantile(t, 0.5)) << " | " << fmt(quantile(t, 0.9))
        << " | " << fmt(quantile(t, 0.5) / median_time[spec.reference], 2) << " | "
        << fmt(quantile(ratio, 0.5)) << " | " << fmt(quantile(cost, 0.5)) << " | "
        << fmt(quantile(clearance, 0.5)) << " |\n";
  }
  // Per problem, as in the paper's Table 1: median time to first solution (ms).
  out << "\n## Median time to first solution per problem (ms)\n\n| problem |";
  for (const auto& p : spec.planners) out << " " << p << " |";
  out << "\n| --- |";
  for (std::size_t i = 0; i < spec.planners.size(); ++i) out << " --- |";
  out << "\n";
  for (const auto& problem : spec.problem_files) {
    out << "| " << fs::path(problem).stem().string() << " |";
    for (const auto& planner : spec.planners) {
      std::vector<double> t;
      int total = 0, solved = 0;
      for (const auto& r : rows)
        if (r.planner == planner && r.problem == problem) {
          ++total;
          if (r.result.solved) ++solved, t.push_back(r.result.time_s * 1e3);
        }
      out << " " << fmt(quantile(t, 0.5))
          << (solved < total ? " (" + std::to_string(total - solved) + " failed)" : "") << " |";
    }
    out << "\n";
  }
}

std::string hostDescription() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores";
}

int run(const BenchOptions& o, const std::string& command) {
  BenchSpec spec = loadSpec(o.file);  // creates no OMPL random generator, so seeding still works
  if (o.runs > 0) spec.runs = o.runs;
  if (o.seed_given) spec.seed = o.seed;
  seedRandom(spec.seed);
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  const PlannerRegistry registry = PlannerRegistry::fromFile(spec.planners_file);
  for (const auto& id : spec.planners) registry.planner(id);  // unknown ids fail before any run
  std::vector<std::pair<std::string, PlanningProblem>> problems;
  for (const auto& f : spec.problem_files) {
    problems.emplace_back(f, loadProblem(f));
    validateQuery(problems.back().second);
  }

  const std::string out_dir = o.out.empty() ? "runs/" + spec.name : o.out;
  fs::create_directories(out_dir);
  std::signal(SIGINT, onInterrupt);

  std::vector<RunRow> rows;
  const std::size_t total = problems.size() * spec.planners.size() * spec.runs;
  const auto t0 = std::chrono::steady_clock::now();
  const bool tty = isatty(STDERR_FILENO);
  for (int run = 0; run < spec.runs && !interrupted; ++run) {
    for (const auto& [file, problem] : problems) {
      for (const auto& planner : spec.planners) {
        if (interrupted) break;
        PlanRequest request;
        request.planner_id = planner;
        request.time_limit_s = spec.time_limit_s;
        rows.push_back({file, planner, run, plan(registry, problem, request)});
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double eta = elapsed / rows.size() * (total - rows.size());
        std::cerr << (tty ? "\r" : "") << "[" << rows.size() << "/" << total << "] " << fmt(elapsed, 0)
                  << " s elapsed, ~" << fmt(eta, 0) << " s left" << (tty ? "   " : "\n") << std::flush;
      }
    }
  }
  if (tty) std::cerr << "\n";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  writeCsv(out_dir + "/results.csv", rows);
  writeSummary(out_dir + "/summary.md", spec, rows, command + "  (" + hostDescription() + ")", wall,
               !interrupted);
  std::cout << "wrote " << out_dir << "/results.csv and " << out_dir << "/summary.md (" << rows.size()
            << " runs" << (interrupted ? ", interrupted" : "") << ")\n";
  return interrupted ? 130 : 0;
}

}  // namespace

void addBenchCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Run a comparative planning benchmark from a bench YAML");
  cmd->add_option("bench", o->file, "Bench YAML (planners, problems, runs, time_limit_s, reference)")
      ->required();
  cmd->add_option("--out", o->out, "Output directory (default runs/<name>)");
  cmd->add_option("--runs", o->runs, "Override the runs per planner and problem")->check(CLI::PositiveNumber);
  auto* seed = cmd->add_option("--seed", o->seed, "OMPL random seed (default: the file's)");
  cmd->callback([o, seed, &action] {
    o->seed_given = seed->count() > 0;
    std::string command = "mavplan bench " + o->file;
    if (!o->out.empty()) command += " --out " + o->out;
    if (o->runs > 0) command += " --runs " + std::to_string(o->runs);
    if (o->seed_given) command += " --seed " + std::to_string(o->seed);
    action = [o, command] { return run(*o, command); };
  });
}

}  // namespace mavplan::cli
