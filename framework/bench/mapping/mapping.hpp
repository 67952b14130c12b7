#pragma once
// The mapping benchmark (`kind: mapping` bench files, e.g. config/bench/mapping.yaml): every
// configured map backend side by side, fed the same scans through the perception pipeline's
// crop + downsample, timing per-scan insertion and per-query costs. See docs/bench/mapping/.
//
// Unit of work: one (run, scan source) pair, index = run * sources + source. A unit runs every
// backend side by side on that source (the backend order rotates per scan, and the ratios are
// taken within a unit), so a unit is what `mavplan bench --jobs/--shard` distributes and what a
// child process runs; its result is one MappingUnitRecord. Every output is made from the
// records, so a sharded sweep merged (`mavplan bench merge`) equals an unsharded one in every
// field that is not a time (counts, points, keys).
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace mavplan::bench::mapping {

struct MappingUnit {
  std::size_t index = 0;
  int run = 0;
  std::string source;  // "real" | "vlp16"
};

// What the outputs need besides the records (kept in the CLI's manifest.json).
struct MappingLayout {
  std::vector<std::string> backends;  // names, in file order; the first is the ratios' reference
  std::vector<std::string> sources;
  int runs = 0;
  std::string description;
  double timeout_s = 600.0;  // wall time of one unit's process before it is killed
};

struct MappingUnitRecord {
  std::size_t index = 0;
  int run = 0;
  std::string source;
  std::string failure;                         // empty: the unit ran; else why not (crash, error, timeout)
  std::size_t scans = 0, points_per_scan = 0;  // points per scan after crop + downsample (mean)
  struct Metric {
    std::string backend, metric, unit;
    double median = 0, p90 = 0, p99 = 0;
    std::size_t count = 0;
  };
  struct ScanRow {
    std::string backend;
    int scan = 0;
    std::size_t points_in = 0, points_inserted = 0;
    double prep_ms = 0, map_insert_ms = 0;
  };
  std::vector<Metric> metrics;
  std::vector<ScanRow> scan_rows;
};

// Parses and checks the file (every backend's type and params against the plugin catalog):
// throws ConfigError naming what is wrong before anything runs.
MappingLayout planMappingBench(const std::string& bench_yaml, std::vector<MappingUnit>& units);
// Runs unit `index` in this process.
MappingUnitRecord runMappingUnit(const std::string& bench_yaml, std::size_t index);

std::string unitRecordToJson(const MappingUnitRecord& record);  // one line
MappingUnitRecord unitRecordFromJson(const std::string& text, const std::string& where);

// From the records (sorted by index; failed or missing units are left out of the figures):
//   results.csv             one row per unit and metric (median/p90/p99 over the unit's samples)
//   scans.csv               one row per inserted scan: points, preparation and insert time
//   summary.csv             medians over runs, and the reference's ratios measured in each run
//   summary.md              the same figures as tables, plus failed units
//   insert_<backend>.svg, insert_<source>_all_backends.svg   insertion-time histograms
// Prints the summary table to `log`.
void writeMappingOutputs(const std::string& out_dir, const MappingLayout& layout,
                         const std::vector<MappingUnitRecord>& records, const std::string& header_md,
                         std::ostream& log);

// Every unit in this process, then the outputs (the standalone mavplan_map_bench). Returns 0, or
// throws ConfigError / std::runtime_error.
int runMappingBench(const std::string& bench_yaml, const std::string& out_dir, std::ostream& log);

}  // namespace mavplan::bench::mapping
