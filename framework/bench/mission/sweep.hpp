#pragma once
// `mavplan bench` kind: mission — missions x seeds x planners x maps, each flight a child
// `mavplan fly` process; results.csv, summary.md and plots/ from the flights' summary.json.
// See docs/bench/bench-tool.md ("kind: mission").
#include <cstddef>
#include <string>
#include <vector>

namespace mavplan::bench::mission {

struct MissionBenchOptions {
  int jobs = 1;       // flights in parallel (timing-sensitive: at most the number of cores)
  std::string shard;  // "I/N": only the flights with index % N == I - 1
};

// Validates the bench file (every mission, planner id and map type) before any flight starts
// (ConfigError listing the valid names), then flies. `out_dir` empty: runs/<name>. Returns 0,
// or 130 when interrupted (SIGINT/SIGTERM; finished flights are kept in the outputs).
int runMissionBench(const std::string& bench_file, const std::string& out_dir, const std::string& command,
                    const MissionBenchOptions& options = {});

// The bench's name, its number of flights and the per-flight timeout_s, from the checked file.
struct MissionBenchShape {
  std::string name;
  std::size_t flights = 0;
  double timeout_s = 0.0;
};
MissionBenchShape missionBenchShape(const std::string& bench_file);

// `mavplan bench merge DIR... --out OUT` for kind: mission directories (their manifest.json
// says so): the flights' rows (runs/<index>/row.json) united by index and the flights' own
// outputs copied into OUT/runs/, after checking the directories are shards of one sweep (same
// bench file and missions). Returns 0, or 1 when flights of the full list are missing.
int runMissionMerge(const std::vector<std::string>& dirs, const std::string& out, const std::string& command);

}  // namespace mavplan::bench::mission
