#pragma once
// kind: mission internals (CLI only): one FlightRow per flight, stored as runs/<index>/row.json
// beside the flight's own `mavplan fly` outputs, and a manifest.json with what the outputs need
// besides the rows. As for kind: planning, the rows are the single source of truth: a sweep,
// a shard and `mavplan bench merge` all write results.csv, summary.md and plots/ from them.
#include "../common/common.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace mavplan::bench::mission {

struct FlightRow {
  std::size_t index = 0;  // position in the full flight list (mission, seed, planner, map)
  std::string mission;    // the mission's name
  std::uint64_t seed = 0;
  std::string planner, map;
  bool reached_goal = false;
  long long collisions = -1;
  double min_clearance_m = NAN, flight_time_s = NAN, distance_m = NAN;
  long long replans = -1;
  double latency_p50 = NAN, latency_p99 = NAN, latency_max = NAN;
  double planner_p50 = NAN, planner_p99 = NAN, path_cost = NAN;
  int exit_status = -1;  // fly's: 0 goal without collision, 1 not; -1 no normal exit
  std::string failure;   // the flight's reason (fly's `reason`) or why the process failed
  bool success() const { return reached_goal && collisions == 0 && exit_status == 0; }
};

struct MissionManifest : ManifestHeader {  // kind "mission"
  std::size_t total_flights = 0;           // the full list, every shard
  std::size_t planned = 0;                 // this directory's flights (its shard's; = total when unsharded)
  bool compares = false;                   // the bench lists several planners or maps: plots group by them
};

std::string rowToJson(const FlightRow& row);  // one line; NaN as null
FlightRow rowFromJson(const std::string& text, const std::string& where);
std::string manifestToJson(const MissionManifest& m);
MissionManifest manifestFromJson(const std::string& text, const std::string& where);

// results.csv, summary.md, plots/{replan_latency_p99,path_cost}.svg; `rows` sorted by index.
void writeMissionOutputs(const std::string& dir, const MissionManifest& m, const std::vector<FlightRow>& rows,
                         bool interrupted);

}  // namespace mavplan::bench::mission
