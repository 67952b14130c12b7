// kind: mission as a BenchKind (flights as child `mavplan fly` processes: sweep.hpp).
#include "sweep.hpp"

#include "../kind.hpp"

#include <mavplan/errors.hpp>

namespace mavplan::bench {

namespace {
class MissionKind final : public BenchKind {
 public:
  SweepShape shape(const SweepOptions& o) const override {
    const mission::MissionBenchShape m = mission::missionBenchShape(o.file);
    SweepShape shape;
    shape.name = m.name;
    shape.units = m.flights;
    shape.unit_timeout_s = m.timeout_s;
    return shape;  // no --resume: a shard flies all its flights again
  }
  int sweep(const SweepOptions& o) const override {
    if (o.resume || o.runs > 0 || o.seed)
      throw ConfigError("kind: mission takes --out, --jobs and --shard (seeds are in " + o.file + ")");
    mission::MissionBenchOptions mo;
    mo.jobs = o.jobs;
    mo.shard = o.shard;
    return mission::runMissionBench(o.file, o.out, o.command, mo);
  }
  int merge(const std::vector<std::string>& dirs, const std::string& out,
            const std::string& command) const override {
    return mission::runMissionMerge(dirs, out, command);
  }
  // A flight's child is `mavplan fly` itself, never `bench-run`.
  int child(const ChildOptions& o) const override {
    throw ConfigError(o.file +
                      ": kind: mission flies its flights as `mavplan fly`; there is no bench-run unit");
  }
};
}  // namespace

const BenchKind& missionKind() {
  static const MissionKind kind;
  return kind;
}

}  // namespace mavplan::bench
