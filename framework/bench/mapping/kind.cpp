// kind: mapping as a BenchKind (the sweep over run x scan-source units: sweep.hpp).
#include "mapping.hpp"
#include "sweep.hpp"

#include "../kind.hpp"

#include <mavplan/errors.hpp>

#include <filesystem>

namespace mavplan::bench {

namespace {
class MappingKind final : public BenchKind {
 public:
  SweepShape shape(const SweepOptions& o) const override {
    std::vector<mapping::MappingUnit> units;
    const mapping::MappingLayout layout = mapping::planMappingBench(o.file, units);
    SweepShape shape;
    shape.name = std::filesystem::path(o.file).stem().string();  // as the sweep names it
    shape.units = units.size();
    shape.unit_timeout_s = layout.timeout_s;
    return shape;
  }
  int sweep(const SweepOptions& o) const override {
    if (o.resume || o.runs > 0 || o.seed)
      throw ConfigError("kind: mapping takes --out, --jobs and --shard (runs are in " + o.file + ")");
    mapping::MappingSweepOptions mo;
    mo.jobs = o.jobs;
    mo.shard = o.shard;
    return mapping::runMappingSweep(o.file, o.out, o.command, mo);
  }
  int merge(const std::vector<std::string>& dirs, const std::string& out,
            const std::string& command) const override {
    return mapping::runMappingMerge(dirs, out, command);
  }
  int child(const ChildOptions& o) const override {
    return mapping::runMappingChild(o.file, o.index, o.result, o.fingerprint);
  }
};
}  // namespace

const BenchKind& mappingKind() {
  static const MappingKind kind;
  return kind;
}

}  // namespace mavplan::bench
