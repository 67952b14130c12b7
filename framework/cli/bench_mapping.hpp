#pragma once
// The mapping benchmark (`kind: mapping` bench files, e.g. config/bench/mapping.yaml): every
// configured map backend side by side, fed the same scans through the perception pipeline's
// crop + downsample, timing per-scan insertion and per-query costs. See docs/bench/mapping/.
#include <ostream>
#include <string>

namespace mavplan::bench {

// Runs the benchmark described by `bench_yaml` and writes into `out_dir` (created):
//   results.csv             one row per run, scenario, backend and metric (median/p90/p99)
//   scans.csv               one row per inserted scan: points, preparation and insert time
//   summary.csv             medians over runs, and the R-tree ratios measured in each run
//   insert_<backend>.svg    histogram of per-scan insertion time (pipeline + insert)
// Prints a summary table to `log`. Returns 0, or throws ConfigError / std::runtime_error.
int runMappingBench(const std::string& bench_yaml, const std::string& out_dir, std::ostream& log);

}  // namespace mavplan::bench
