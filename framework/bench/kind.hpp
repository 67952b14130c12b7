#pragma once
// The bench library's one entry point: a kind (planning, mapping, mission) found by name in a
// kind -> factory map. Each kind loads and checks its bench file, lists its units, runs them on
// the one process pool (common/process_pool.hpp), merges shard directories and writes its
// outputs; the CLI's `mavplan bench` only parses options and picks the kind. See README.md.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mavplan::bench {

struct SweepOptions {
  std::string file;     // the bench YAML
  std::string out;      // output directory; empty: runs/<name>
  std::string command;  // the command line, for the manifest
  int jobs = 1;
  std::string shard;                  // "I/N" or empty
  int runs = 0;                       // planning: every experiment's runs (0: the file's)
  std::optional<std::uint64_t> seed;  // planning: the bench seed (none: the file's)
  bool resume = false;                // planning: keep the finished runs already in `out`
};

// One unit of a sweep in this process: the hidden `mavplan bench-run`, started by the pool.
struct ChildOptions {
  std::string file, result, fingerprint;
  std::size_t index = 0;
  int runs = 0;
  std::optional<std::uint64_t> seed;
};

// What a scheduler needs to know of a sweep before it runs: how many units (the --shard
// granularity), the most one unit may take, and whether a shard can be resumed.
struct SweepShape {
  std::string name;             // the bench's name
  std::size_t units = 0;        // runs (planning), units (mapping) or flights (mission)
  double unit_timeout_s = 0.0;  // the longest a unit's process may run before it is killed
  double unit_memory_mb = 0.0;  // the largest memory_limit_mb of a unit; 0: none set
  bool resumable = false;       // a shard rerun with --resume keeps its finished units
};

class BenchKind {
 public:
  // Loads and checks the bench file as sweep() would, without running anything.
  virtual SweepShape shape(const SweepOptions& options) const = 0;
  virtual ~BenchKind() = default;
  // Checks the whole file before any unit starts, runs the units, writes the outputs.
  // Returns 0, or 130 when interrupted (finished units are kept in the outputs).
  virtual int sweep(const SweepOptions& options) const = 0;
  // `mavplan bench merge`: shard directories of this kind into `out`. Returns 0, or 1 when
  // units of the full list are missing.
  virtual int merge(const std::vector<std::string>& dirs, const std::string& out,
                    const std::string& command) const = 0;
  // One unit; its record is written to options.result. Returns 0, or 3 after writing a record
  // that says why it failed.
  virtual int child(const ChildOptions& options) const = 0;
};

std::vector<std::string> benchKinds();  // "planning", "mapping", "mission"
// The kind named `kind`; ConfigError listing the kinds for an unknown one.
const BenchKind& findBenchKind(const std::string& kind);
// The `kind:` of a bench file (planning when absent); ConfigError naming the file.
std::string benchFileKind(const std::string& path);
// The kind of a shard directory's manifest.json (planning when absent); ConfigError naming it.
std::string manifestKind(const std::string& dir);

// The kinds' own objects (planning/kind.cpp, mapping/kind.cpp, mission/kind.cpp).
const BenchKind& planningKind();
const BenchKind& mappingKind();
const BenchKind& missionKind();

}  // namespace mavplan::bench
