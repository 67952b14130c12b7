#pragma once
// `mavplan bench` kind: mapping over the shared process pool: each unit of work (run x scan
// source, see mapping/mapping.hpp) is a child `mavplan bench-run` process writing
// runs/<index>.json; manifest.json holds the layout, so `bench merge` needs no bench file.
#include <string>
#include <vector>

namespace mavplan::bench::mapping {

struct MappingSweepOptions {
  int jobs = 1;       // units in parallel: timing runs want 1 (units compete for cores and caches)
  std::string shard;  // "I/N": only the units with index % N == I - 1
};

// Checks the file (before any unit starts), runs the units, writes the outputs. Returns 0, or
// 130 when interrupted (finished units are kept in the outputs).
int runMappingSweep(const std::string& bench_file, const std::string& out_dir, const std::string& command,
                    const MappingSweepOptions& options);

// The hidden child: unit `index`, its record written to `result` (via rename). Exit 0, or 3
// after writing a record whose failure says why.
int runMappingChild(const std::string& bench_file, std::size_t index, const std::string& result,
                    const std::string& fingerprint);

// `mavplan bench merge` of kind: mapping directories.
int runMappingMerge(const std::vector<std::string>& dirs, const std::string& out, const std::string& command);

}  // namespace mavplan::bench::mapping
