// The planning bench's plots (time and length per planner, cost over time), on the plotting
// module in common/plots.hpp.
#include "../common/plots.hpp"
#include "planning.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace mavplan::bench::planning {

namespace {

// Median best cost over runs at each time of a common grid (runs without a solution yet are
// skipped at that time; a point appears once half the runs have one).
std::vector<std::pair<double, double>> medianCostCurve(const std::vector<const RunRecord*>& runs,
                                                       double budget_s) {
  std::vector<std::pair<double, double>> out;
  const int steps = 100;
  for (int k = 1; k <= steps; ++k) {
    const double t = budget_s * k / steps;
    std::vector<double> costs;
    for (const RunRecord* r : runs) {
      double c = std::nan("");
      for (const auto& [pt, pc] : r->progress)
        if (pt <= t) c = pc;
      if (!std::isnan(c)) costs.push_back(c);
    }
    if (!runs.empty() && costs.size() * 2 >= runs.size()) out.emplace_back(t, quantile(costs, 0.5));
  }
  return out;
}

}  // namespace

std::vector<std::string> writePlots(const std::string& dir, const Manifest& m,
                                    const std::vector<RunRecord>& records) {
  const std::string plot_dir = dir + "/plots";
  std::filesystem::create_directories(plot_dir);
  std::vector<std::string> written;
  for (const ExperimentInfo& e : m.experiments) {
    std::vector<plots::Series> times, lengths;
    std::vector<double> all_times;
    for (const auto& planner : e.planners) {
      plots::Series t{planner, {}}, l{planner, {}};
      for (const auto& r : records)
        if (r.experiment == e.name && r.planner == planner && r.solved) {
          t.values.push_back(r.time_s * 1e3);
          l.values.push_back(r.smoothed_length_m);
        }
      all_times.insert(all_times.end(), t.values.begin(), t.values.end());
      times.push_back(std::move(t));
      lengths.push_back(std::move(l));
    }
    // Log time axis when planners differ by orders of magnitude (sub-ms RRTConnect vs A*).
    const auto [mn, mx] = std::minmax_element(all_times.begin(), all_times.end());
    const bool log_time = !all_times.empty() && *mn > 0 && *mx / *mn > 50;
    const std::string base = plot_dir + "/" + e.name;
    plots::boxStripPlot(
        e.name + ": time to " + (e.rule == "first_solution" ? "first solution" : "end of budget"),
        std::string("time (ms") + (log_time ? ", log scale)" : ")"), times, log_time)
        .save(base + "_time.svg");
    plots::boxStripPlot(e.name + ": smoothed path length (solved runs)", "smoothed length (m)", lengths,
                        false)
        .save(base + "_length.svg");
    written.push_back(base + "_time.svg");
    written.push_back(base + "_length.svg");
    if (e.rule == "time_budget") {
      std::vector<plots::Curve> curves;
      for (const auto& planner : e.planners) {
        std::vector<const RunRecord*> runs;
        for (const auto& r : records)
          if (r.experiment == e.name && r.planner == planner && r.failure.empty()) runs.push_back(&r);
        curves.push_back({planner, medianCostCurve(runs, e.time_limit_s)});
      }
      plots::curvePlot(e.name + ": median best cost over time", "time (s)", "best cost (path length, m)",
                       curves, true)
          .save(base + "_cost_over_time.svg");
      written.push_back(base + "_cost_over_time.svg");
    }
  }
  return written;
}

}  // namespace mavplan::bench::planning
