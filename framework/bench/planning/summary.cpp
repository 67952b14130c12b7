// summary.md: one table per experiment, computed only from the run records (the same rows as
// results.csv), so anyone can recompute every figure from the CSV.
#include "planning.hpp"

#include <cmath>
#include <fstream>
#include <map>

namespace mavplan::bench::planning {

namespace {

std::vector<RunRecord> ofExperiment(const std::vector<RunRecord>& records, const std::string& name) {
  std::vector<RunRecord> out;
  for (const auto& r : records)
    if (r.experiment == name) out.push_back(r);
  return out;
}

}  // namespace

void writeSummary(const std::string& path, const Manifest& m, const std::vector<RunRecord>& records,
                  bool complete) {
  std::ofstream out(path);
  out << "# " << m.bench_name << "\n\n";
  out << "Command: `" << m.command << "`  \n";
  out << "Machine: " << m.cpu << " (" << m.host << "); started " << m.started_at << " (UTC); wall "
      << fmt(m.wall_s, 1) << " s.  \n";
  out << "Runs: " << records.size() << " of " << m.total_runs
      << (complete ? "" : " (**incomplete**: interrupted or missing shards)") << "; bench seed " << m.seed
      << " (each run's OMPL seed is derived from it and the run's index, see results.csv).\n\n";
  out << "Definitions: *success* = exact solutions / recorded runs (failed processes count as unsolved). "
         "*Time* = wall time inside `Planner::solve`, over solved runs. *time / ref* = median time / the "
         "reference "
         "planner's median time. *length / ref* = median over solved runs of smoothed length / the "
         "reference's "
         "median smoothed length on the same problem. *path_cost* = the paper's qᵀAq / TᵀAT (median).\n";

  for (const ExperimentInfo& e : m.experiments) {
    const std::vector<RunRecord> rows = ofExperiment(records, e.name);
    out << "\n## " << e.name << "\n\n";
    out << "Termination: "
        << (e.rule == "first_solution" ? "first exact solution, cap " : "fixed time budget ")
        << e.time_limit_s << " s; " << e.problems.size() << " problems x " << e.planners.size()
        << " planners x " << e.runs << " runs; reference `" << e.reference << "`"
        << (e.memory_limit_mb > 0 ? "; memory cap " + fmt(e.memory_limit_mb, 0) + " MB" : "") << ".\n\n";

    std::map<std::string, double> ref_length;  // problem -> reference median smoothed length
    {
      std::map<std::string, std::vector<double>> v;
      for (const auto& r : rows)
        if (r.planner == e.reference && r.solved) v[r.problem].push_back(r.smoothed_length_m);
      for (auto& [p, l] : v) ref_length[p] = quantile(l, 0.5);
    }
    auto solvedTimesMs = [&](const std::string& planner) {
      std::vector<double> t;
      for (const auto& r : rows)
        if (r.planner == planner && r.solved) t.push_back(r.time_s * 1e3);
      return t;
    };
    const double ref_time = quantile(solvedTimesMs(e.reference), 0.5);
    const bool budget = e.rule == "time_budget";

    out << "| planner | success | failed | median time (ms) | p90 time (ms) | time / ref | length / ref | "
           "path_cost | min clearance (m) |"
        << (budget ? " final cost (m) | final cost / ref |" : "") << "\n";
    out << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |" << (budget ? " --- | --- |" : "")
        << "\n";
    std::map<std::string, double> final_cost;
    for (const auto& planner : e.planners) {
      std::vector<double> c;
      for (const auto& r : rows)
        if (r.planner == planner && r.solved) c.push_back(r.best_cost);
      final_cost[planner] = quantile(c, 0.5);
    }
    for (const auto& planner : e.planners) {
      int total = 0, solved = 0, failed = 0;
      std::vector<double> ratio, cost, clearance;
      for (const auto& r : rows) {
        if (r.planner != planner) continue;
        ++total;
        failed += !r.failure.empty();
        if (!r.solved) continue;
        ++solved;
        cost.push_back(r.path_cost);
        clearance.push_back(r.min_clearance_m);
        if (auto it = ref_length.find(r.problem); it != ref_length.end() && it->second > 0)
          ratio.push_back(r.smoothed_length_m / it->second);
      }
      const std::vector<double> t = solvedTimesMs(planner);
      out << "| " << planner << " | " << fmt(total ? 100.0 * solved / total : std::nan(""), 1) << " % ("
          << solved << "/" << total << ") | " << failed << " | " << fmt(quantile(t, 0.5)) << " | "
          << fmt(quantile(t, 0.9)) << " | " << fmt(quantile(t, 0.5) / ref_time, 3) << " | "
          << fmt(quantile(ratio, 0.5)) << " | " << fmt(quantile(cost, 0.5)) << " | "
          << fmt(quantile(clearance, 0.5)) << " |";
      if (budget)
        out << " " << fmt(final_cost[planner]) << " | " << fmt(final_cost[planner] / final_cost[e.reference])
            << " |";
      out << "\n";
    }

    out << "\nMedian time to first solution per problem (ms):\n\n| problem |";
    for (const auto& p : e.planners) out << " " << p << " |";
    out << "\n| --- |";
    for (std::size_t i = 0; i < e.planners.size(); ++i) out << " --- |";
    out << "\n";
    for (const auto& problem : e.problems) {
      out << "| " << problem << " |";
      for (const auto& planner : e.planners) {
        std::vector<double> t;
        int total = 0, solved = 0;
        for (const auto& r : rows)
          if (r.planner == planner && r.problem == problem) {
            ++total;
            if (r.solved) ++solved, t.push_back(r.time_s * 1e3);
          }
        out << " " << fmt(quantile(t, 0.5))
            << (solved < total ? " (" + std::to_string(total - solved) + " unsolved)" : "") << " |";
      }
      out << "\n";
    }

    int listed = 0, failures = 0;
    for (const auto& r : rows) failures += !r.failure.empty();
    if (failures) {
      out << "\nFailed runs (" << failures << "):\n\n";
      for (const auto& r : rows)
        if (!r.failure.empty() && listed++ < 20)
          out << "- run " << r.index << " (" << r.planner << " on " << r.problem << ", seed " << r.seed
              << "): " << r.failure << "\n";
      if (failures > 20) out << "- ... see results.csv\n";
    }
    out << "\nPlots: [time](plots/" << e.name << "_time.svg), [length](plots/" << e.name << "_length.svg)";
    if (budget) out << ", [cost over time](plots/" << e.name << "_cost_over_time.svg)";
    out << ". OMPL logs: `ompl/" << e.name
        << "__*.log` (`ompl_benchmark_statistics ompl/*.log -d bench.db`).\n";
  }
}

}  // namespace mavplan::bench::planning
