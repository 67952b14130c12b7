#pragma once
// Missions: a YAML file naming the drone, map, perception, planner, estimator and controller
// settings and the waypoints; runMission() flies it with the Executive and measures the flight.
// `mavplan fly` is a thin CLI over these; a `kind: mission` bench can call runMission directly.
//
//   name: forest_moving                              # optional; default the file stem
//   drone: {type: mavplan::SimDrone, params: {world_file: ../sim_worlds/forest_moving.yaml}}
//   map: {type: mavplan::RTreeMap, params: {resolution_m: 0.2}}
//   perception: ../perception.yaml | {merge_scans: 3, ...}   # a file with a `perception:` key, or the block
//   planner: improved_rrtstar                        # registry id
//   planners: ../planners.yaml                       # optional registry file
//   robot: {radius_m: 0.3}
//   estimator: {split_distance_m, replanning_distance_m, delta_m, obs_avoid_distance_m, spline_step_m,
//               safety_margin_m}
//   controller: {max_speed_mps, max_accel_mps2, max_yaw_rate_rps, yaw_gain_per_s, command_rate_hz}
//   executive: {odometry_rate_hz, estimator_rate_hz, takeoff_altitude_m, keep_flying_while_replanning,
//               keep_flying_min_distance_m, fail_safe_distance_m, escape_speed_mps, evade_time_to_contact_s,
//               retry_delay_s, max_consecutive_failures, planner_time_limit_s, planning_margin_m,
//               min_altitude_m, max_altitude_m}
//   timeouts: {mission_s, odometry_s, clouds_s, planner_s, first_odometry_s}
//   waypoints: [[0, 0, 2], [50, 0, 2]]   | waypoints: {csv: path.csv}
#include <mavplan/config.hpp>
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/prediction_score.hpp>
#include <mavplan/executive/replanner.hpp>
#include <mavplan/perception/pipeline_config.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/simulation_truth.hpp>
#include <mavplan/stats.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace mavplan::executive {

struct MissionSpec {
  std::string name;
  std::string source;  // the mission file
  std::string drone_type;
  ParamValues drone_params;  // validated against the plugin's specs
  std::string map_type;
  ParamValues map_params;
  std::optional<perception::PipelineConfig> perception;  // none: clouds only transformed to the world
  // The catalog the drone and map types were found in; runMission makes them from it.
  std::shared_ptr<const PluginCatalog> catalog;
  std::string planners_file;  // registry file; empty: PlannerRegistry::defaultFile()
  ExecutiveConfig executive;
  ReplannerConfig replanner;
  Path3 waypoints;
};

// Throws ConfigError (file:line:col, key path) on any bad or unknown key, unknown plugin type
// (listing the known ones) or bad parameter value. Plugin types are looked up in `catalog`,
// or without one in a catalog over the default search path ($MAVPLAN_PLUGIN_PATH, the
// install's plugin directory) made for this mission.
MissionSpec loadMission(const std::string& path, std::shared_ptr<const PluginCatalog> catalog = nullptr);

struct MissionOptions {
  std::optional<std::uint64_t> seed;   // drone `seed` param and OMPL's RNG
  std::optional<double> speed;         // drone `real_time_factor`
  std::optional<std::string> planner;  // registry id
  std::optional<std::string> map_type;
  bool lock_step = false;  // also executive.lock_step: a flight that replays from its seed
  std::function<void(const Progress&)> progress;
  const std::atomic<bool>* interrupt = nullptr;  // set (e.g. by SIGINT) to end the flight early
  // Told each warning as it arises, before take-off (e.g. a speed lowered to the safe cap).
  std::function<void(const std::string&)> warn;
  // Non-empty: an existing directory the flight record streams into as it is flown
  // (trajectory, commands, cycles, events CSVs; flight_record.hpp), so memory stays flat on a
  // long flight; writeMissionOutputs then adds the rest. Empty: kept in MissionResult::run.
  std::string record_dir;
};

struct MissionResult {
  std::string name;
  std::string planner_id;
  std::string map_type;
  std::uint64_t seed = 0;
  double speed = 1.0;
  bool reached_goal = false;
  std::size_t collisions = 0;
  std::vector<GroundTruth::Contact> contacts;  // when and with what (simulators that know)
  double min_clearance_m = std::numeric_limits<double>::quiet_NaN();
  double flight_time_s = 0.0;
  double distance_m = 0.0;
  std::size_t replans = 0;  // solved replans whose T_projected was put in use
  std::size_t replan_failures = 0;
  Percentiles replan_latency_ms;   // conflict first found -> new T_online in use, retries included
  Percentiles request_latency_ms;  // one request -> its T_online in use (the last attempt only)
  Percentiles planner_time_ms;
  double path_cost = std::numeric_limits<double>::quiet_NaN();  // flown path vs T_target
  double command_rate_hz = 0.0;                                 // measured on the drone's clock
  std::string final_state;
  std::string reason;
  DroneCounters drone_counters;    // what the drone backend received and dropped (DroneInterface::counters)
  Percentiles estimator_cycle_ms;  // wall time of each estimator cycle's work
  Percentiles cross_track_m;       // P_current from the path followed, Following cycles
  double process_cpu_s = 0.0;      // CPU (user + system) of this process during the flight
  // The CSV logs were streamed to MissionOptions::record_dir; `run` then holds a thinned
  // trajectory (at most 4,096 samples, even over the flight), no commands, cycles or events.
  bool record_streamed = false;
  double safe_speed_mps = 0.0;        // the cap every commanded speed was held to (speed_cap.hpp)
  std::vector<std::string> warnings;  // what was changed to fly safely, and why
  ExecutiveResult run;
  std::optional<WorldSketch> sketch;
  std::optional<PredictionScore> prediction;  // a simulator with movers, motion on
};

MissionResult runMission(const MissionSpec& spec, const MissionOptions& options = {});

// summary.json, trajectory.csv, commands.csv, cycles.csv, events.csv, target.csv,
// moving_tracks.csv and flight.svg into `dir` (created); the four logs only when they were not
// streamed there. Throws std::runtime_error naming the file on failure.
void writeMissionOutputs(const MissionResult& result, const std::string& dir);
std::string summaryJson(const MissionResult& result);
// The picture: top view (x-y) above side view (x-z).
void writeFlightSvg(const MissionResult& result, const std::string& path);

}  // namespace mavplan::executive
