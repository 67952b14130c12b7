// Mission files and runMission(): plugins from the catalog, the perception pipeline, a planner
// registry replanner, the Executive; then the flight's measures from the executive's records
// and the simulator's ground truth.
#include <mavplan/executive/mission.hpp>
#include <mavplan/path_metrics.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/registry.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace mavplan::executive {

namespace {

const PluginCatalog& catalog() {
  static const PluginCatalog instance;  // the default search path, opened once
  return instance;
}

void readEstimator(const ConfigNode& n, EstimatorConfig& c) {
  n.allowOnly({"split_distance_m", "replanning_distance_m", "delta_m", "obs_avoid_distance_m",
               "spline_step_m", "safety_margin_m", "spline_degree", "margin_exit_m"});
  c.split_distance_m = n.getDouble("split_distance_m", c.split_distance_m, 0.01, 1e4);
  c.replanning_distance_m = n.getDouble("replanning_distance_m", c.replanning_distance_m, 0.1, 1e4);
  c.delta_m = n.getDouble("delta_m", c.delta_m, 0.01, 100);
  c.obs_avoid_distance_m = n.getDouble("obs_avoid_distance_m", c.obs_avoid_distance_m, 0.1, 1e4);
  c.spline_step_m = n.getDouble("spline_step_m", c.spline_step_m, 0.01, 100);
  c.safety_margin_m = n.getDouble("safety_margin_m", c.safety_margin_m, 0.0, 100);
  c.spline_degree = static_cast<int>(n.getInt("spline_degree", c.spline_degree, 1, 5));
  c.margin_exit_m = n.getDouble("margin_exit_m", c.margin_exit_m, 0.0, 100);
  if (c.obs_avoid_distance_m > c.replanning_distance_m)
    n.fail("obs_avoid_distance_m must not exceed replanning_distance_m");
}

void readController(const ConfigNode& n, ControllerConfig& c) {
  n.allowOnly({"max_speed_mps", "max_accel_mps2", "max_yaw_rate_rps", "yaw_gain_per_s", "command_rate_hz"});
  c.max_speed_mps = n.getDouble("max_speed_mps", c.max_speed_mps, 0.01, 100);
  c.max_accel_mps2 = n.getDouble("max_accel_mps2", c.max_accel_mps2, 0.01, 100);
  c.max_yaw_rate_rps = n.getDouble("max_yaw_rate_rps", c.max_yaw_rate_rps, 0.01, 100);
  c.yaw_gain_per_s = n.getDouble("yaw_gain_per_s", c.yaw_gain_per_s, 0.01, 100);
  c.command_rate_hz = n.getDouble("command_rate_hz", c.command_rate_hz, 0.1, 1000);
}

void readExecutive(const ConfigNode& n, ExecutiveConfig& c, ReplannerConfig& r) {
  n.allowOnly({"odometry_rate_hz",
               "estimator_rate_hz",
               "takeoff_altitude_m",
               "keep_flying_while_replanning",
               "keep_flying_min_distance_m",
               "fail_safe_distance_m",
               "escape_speed_mps",
               "clearance_brake_mps2",
               "evade_time_to_contact_s",
               "retry_delay_s",
               "max_consecutive_failures",
               "planner_time_limit_s",
               "fallback_planner",
               "primary_time_limit_s",
               "start_escape_m",
               "backoff_after_failures",
               "backoff_s",
               "planning_margin_m",
               "min_altitude_m",
               "max_altitude_m"});
  c.odometry_rate_hz = n.getDouble("odometry_rate_hz", c.odometry_rate_hz, 0.1, 1000);
  c.estimator_rate_hz = n.getDouble("estimator_rate_hz", c.estimator_rate_hz, 0.1, 1000);
  if (n.has("takeoff_altitude_m"))
    c.takeoff_altitude_m = n.required("takeoff_altitude_m").asDouble(0.01, 1e4);
  c.keep_flying_while_replanning = n.getBool("keep_flying_while_replanning", c.keep_flying_while_replanning);
  c.keep_flying_min_distance_m =
      n.getDouble("keep_flying_min_distance_m", c.keep_flying_min_distance_m, 0.01, 1e3);
  c.fail_safe_distance_m = n.getDouble("fail_safe_distance_m", c.fail_safe_distance_m, 0.0, 100);
  c.escape_speed_mps = n.getDouble("escape_speed_mps", c.escape_speed_mps, 0.01, 100);
  c.clearance_brake_mps2 = n.getDouble("clearance_brake_mps2", c.clearance_brake_mps2, 0.0, 100);
  c.evade_time_to_contact_s = n.getDouble("evade_time_to_contact_s", c.evade_time_to_contact_s, 0.0, 100);
  c.retry_delay_s = n.getDouble("retry_delay_s", c.retry_delay_s, 0.001, 1e3);
  c.max_consecutive_failures =
      static_cast<int>(n.getInt("max_consecutive_failures", c.max_consecutive_failures, 1, 1000000));
  r.time_limit_s = n.getDouble("planner_time_limit_s", r.time_limit_s, 0.001, 1e3);
  r.fallback_planner_id = n.getString("fallback_planner", r.fallback_planner_id);
  r.primary_time_limit_s = n.getDouble("primary_time_limit_s", r.primary_time_limit_s, 0.0, 1e3);
  c.backoff_after_failures =
      static_cast<int>(n.getInt("backoff_after_failures", c.backoff_after_failures, 0, 1000000));
  c.backoff_s = n.getDouble("backoff_s", c.backoff_s, 0.01, 1e3);
  r.start_escape_m = n.getDouble("start_escape_m", r.start_escape_m, 0.0, 100);
  r.bounds_margin_m = n.getDouble("planning_margin_m", r.bounds_margin_m, 0.0, 1e3);
  r.min_altitude_m = n.getDouble("min_altitude_m", r.min_altitude_m, -1e4, 1e4);
  r.max_altitude_m = n.getDouble("max_altitude_m", r.max_altitude_m, -1e4, 1e9);
}

// Speeds (and the evasion's acceleration) not given follow the controller's limits (read before this block).
void readMotion(const ConfigNode& n, MotionConfig& c, double max_speed_mps, double max_accel_mps2) {
  n.allowOnly({"enabled",
               "voxel_m",
               "min_height_m",
               "max_range_m",
               "max_cluster_extent_m",
               "min_cluster_points",
               "fov_up_deg",
               "fov_down_deg",
               "fov_edge_deg",
               "association_gate_m",
               "velocity_window_s",
               "min_track_span_s",
               "min_speed_mps",
               "max_speed_mps",
               "track_timeout_s",
               "inflation_m",
               "prediction_horizon_s",
               "early_slack_s",
               "late_slack_s",
               "slack_growth",
               "planning_speed_mps",
               "plan_margin_m",
               "evade_horizon_s",
               "evade_distance_m",
               "evade_speed_mps",
               "evade_accel_mps2"});
  c.enabled = n.getBool("enabled", true);  // a motion block means "on" unless it says otherwise
  c.voxel_m = n.getDouble("voxel_m", c.voxel_m, 0.01, 10);
  c.min_height_m = n.getDouble("min_height_m", c.min_height_m, -1e4, 1e4);
  c.max_range_m = n.getDouble("max_range_m", c.max_range_m, 0.1, 1e3);
  c.max_cluster_extent_m = n.getDouble("max_cluster_extent_m", c.max_cluster_extent_m, 0.01, 100);
  c.min_cluster_points = static_cast<int>(n.getInt("min_cluster_points", c.min_cluster_points, 1, 1000000));
  c.fov_up_deg = n.getDouble("fov_up_deg", c.fov_up_deg, -90, 90);
  c.fov_down_deg = n.getDouble("fov_down_deg", c.fov_down_deg, -90, 90);
  c.fov_edge_deg = n.getDouble("fov_edge_deg", c.fov_edge_deg, 0, 90);
  c.association_gate_m = n.getDouble("association_gate_m", c.association_gate_m, 0.01, 100);
  c.velocity_window_s = n.getDouble("velocity_window_s", c.velocity_window_s, 0.01, 100);
  c.min_track_span_s = n.getDouble("min_track_span_s", c.min_track_span_s, 0.01, 100);
  c.min_speed_mps = n.getDouble("min_speed_mps", c.min_speed_mps, 0.001, 100);
  c.max_speed_mps = n.getDouble("max_speed_mps", c.max_speed_mps, 0.01, 1000);
  c.track_timeout_s = n.getDouble("track_timeout_s", c.track_timeout_s, 0.01, 100);
  c.inflation_m = n.getDouble("inflation_m", c.inflation_m, 0.0, 100);
  c.prediction_horizon_s = n.getDouble("prediction_horizon_s", c.prediction_horizon_s, 0.01, 1000);
  c.early_slack_s = n.getDouble("early_slack_s", c.early_slack_s, 0.0, 1000);
  c.late_slack_s = n.getDouble("late_slack_s", c.late_slack_s, 0.0, 1000);
  c.slack_growth = n.getDouble("slack_growth", c.slack_growth, 0.0, 0.99);
  c.planning_speed_mps = n.getDouble("planning_speed_mps", max_speed_mps, 0.01, 100);
  c.plan_margin_m = n.getDouble("plan_margin_m", c.plan_margin_m, 0.0, 100);
  c.evade_horizon_s = n.getDouble("evade_horizon_s", c.evade_horizon_s, 0.01, 100);
  c.evade_distance_m = n.getDouble("evade_distance_m", c.evade_distance_m, 0.0, 100);
  c.evade_speed_mps = n.getDouble("evade_speed_mps", max_speed_mps, 0.01, 100);
  c.evade_accel_mps2 = n.getDouble("evade_accel_mps2", max_accel_mps2, 0.01, 100);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    n.fail(e.what());
  }
}

void readTimeouts(const ConfigNode& n, ExecutiveConfig& c) {
  n.allowOnly({"mission_s", "odometry_s", "clouds_s", "planner_s", "first_odometry_s"});
  c.mission_timeout_s = n.getDouble("mission_s", c.mission_timeout_s, 0.1, 1e7);
  c.odometry_timeout_s = n.getDouble("odometry_s", c.odometry_timeout_s, 0.001, 1e4);
  c.cloud_timeout_s = n.getDouble("clouds_s", c.cloud_timeout_s, 0.001, 1e4);
  c.planner_timeout_s = n.getDouble("planner_s", c.planner_timeout_s, 0.001, 1e4);
  c.first_odometry_timeout_s = n.getDouble("first_odometry_s", c.first_odometry_timeout_s, 0.001, 1e4);
}

double trajectoryLength(const std::vector<TrajectorySample>& t, double from_s) {
  double d = 0.0;
  const TrajectorySample* prev = nullptr;
  for (const auto& s : t) {
    if (s.t_s < from_s) continue;
    if (prev) d += (s.position - prev->position).norm();
    prev = &s;
  }
  return d;
}

}  // namespace

MissionSpec loadMission(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly({"name", "description", "drone", "map", "perception", "planner", "planners", "robot",
                  "estimator", "controller", "executive", "motion", "timeouts", "waypoints"});
  MissionSpec m;
  m.source = path;
  m.name = root.getString("name", std::filesystem::path(path).stem().string());

  const ConfigNode drone = root.required("drone");
  drone.allowOnly({"type", "params"});
  m.drone_type = drone.required("type").asString();
  const PluginEntry& drone_entry = catalog().find(PluginKind::Drone, m.drone_type);
  m.drone_params = readPluginParams(drone.optional("params"), drone_entry.cls->params);
  // Files named in the mission are relative to the mission file.
  if (m.drone_params.has("world_file")) {
    const std::string w = m.drone_params.getString("world_file");
    if (!w.empty()) m.drone_params.set("world_file", drone.resolvePath(w));
  }

  const ConfigNode map = root.required("map");
  map.allowOnly({"type", "params"});
  m.map_type = map.required("type").asString();
  m.map_params =
      readPluginParams(map.optional("params"), catalog().find(PluginKind::Map, m.map_type).cls->params);

  if (auto p = root.optional("perception")) {
    if (p->isScalar()) {
      const ConfigNode file = ConfigNode::loadFile(p->resolvePath(p->asString()));
      file.allowOnly({"perception"});
      m.perception = file.required("perception");
    } else {
      m.perception = *p;
    }
    perception::readPipelineConfig(*m.perception);  // validate now, with file:line
  }

  m.replanner.planner_id = root.getString("planner", "");
  if (auto f = root.optional("planners")) m.planners_file = f->resolvePath(f->asString());

  if (auto robot = root.optional("robot")) {
    robot->allowOnly({"radius_m"});
    const double r = robot->getDouble("radius_m", 0.3, 0.01, 100);
    m.executive.estimator.body = RobotBody::sphere(r);
  }
  m.replanner.body = m.executive.estimator.body;
  if (auto n = root.optional("estimator")) readEstimator(*n, m.executive.estimator);
  m.replanner.safety_margin_m = m.executive.estimator.safety_margin_m;
  if (auto n = root.optional("controller")) readController(*n, m.executive.controller);
  if (auto n = root.optional("executive")) readExecutive(*n, m.executive, m.replanner);
  if (auto n = root.optional("motion"))
    readMotion(*n, m.executive.motion, m.executive.controller.max_speed_mps,
               m.executive.controller.max_accel_mps2);
  if (auto n = root.optional("timeouts")) readTimeouts(*n, m.executive);

  const ConfigNode wp = root.required("waypoints");
  if (wp.isMap()) {
    wp.allowOnly({"csv"});
    const ConfigNode csv = wp.required("csv");
    m.waypoints = readWaypointsCsv(csv.resolvePath(csv.asString()));
  } else {
    m.waypoints = wp.asVec3List();
    for (const Vec3& w : m.waypoints)
      if (!w.allFinite()) wp.fail("waypoints must be finite numbers");
  }
  if (m.waypoints.size() < 2) wp.fail("a mission needs at least two waypoints");
  try {
    m.executive.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(e.what());
  }
  return m;
}

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  p.count = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * v.size()));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  p.p50 = rank(0.5);
  p.p99 = rank(0.99);
  p.max = v.back();
  return p;
}

MissionResult runMission(const MissionSpec& spec, const MissionOptions& options) {
  MissionResult out;
  out.name = spec.name;
  ParamValues drone_params = spec.drone_params;
  if (drone_params.has("seed")) {
    if (options.seed) drone_params.set("seed", static_cast<std::int64_t>(*options.seed));
    out.seed = static_cast<std::uint64_t>(drone_params.getInt("seed"));
  } else if (options.seed) {
    out.seed = *options.seed;
  }
  seedRandom(out.seed + 1);  // before any planner exists (see planning.hpp)
  if (drone_params.has("real_time_factor")) {
    if (options.speed) drone_params.set("real_time_factor", *options.speed);
    out.speed = drone_params.getDouble("real_time_factor");
  }
  const std::string map_type = options.map_type ? *options.map_type : spec.map_type;
  out.map_type = map_type;
  ParamValues map_params = spec.map_params;
  const PluginEntry& map_entry = catalog().find(PluginKind::Map, map_type);
  if (options.map_type && *options.map_type != spec.map_type)
    map_params = readPluginParams(std::nullopt, map_entry.cls->params);  // another type: its defaults

  auto registry = std::make_shared<const PlannerRegistry>(PlannerRegistry::fromFile(
      spec.planners_file.empty() ? PlannerRegistry::defaultFile() : spec.planners_file));
  ReplannerConfig rc = spec.replanner;
  if (options.planner) rc.planner_id = *options.planner;
  if (rc.planner_id.empty()) rc.planner_id = registry->defaultPlannerId();
  registry->planner(rc.planner_id);  // unknown id: ConfigError listing the ids
  if (!rc.fallback_planner_id.empty()) registry->planner(rc.fallback_planner_id);
  out.planner_id = rc.planner_id;

  std::shared_ptr<DroneInterface> drone =
      makeDrone(catalog().find(PluginKind::Drone, spec.drone_type), drone_params);
  std::shared_ptr<ObstacleMap> map = makeMap(map_entry, map_params);

  CloudProcessor processor = transformToWorld;
  if (spec.perception) {
    auto pipeline =
        std::make_shared<perception::CloudPipeline>(perception::readPipelineConfig(*spec.perception));
    // Only the cloud thread calls the processor, so the pipeline has one owner.
    processor = [pipeline](const PointCloud& cloud, const Pose& pose) {
      return pipeline->process(cloud, pose).cloud;
    };
  }

  Executive exec(drone, map, spec.waypoints, spec.executive, makeRegistryReplanner(registry, rc), processor);
  exec.setProgressCallback([&](const Progress& p) {
    if (options.interrupt && options.interrupt->load()) exec.requestStop();
    if (options.progress) options.progress(p);
  });
  out.run = exec.run();
  out.sketch = drone->worldSketch();
  if (auto gt = drone->groundTruth()) {
    out.collisions = gt->collisions;
    out.contacts = gt->contacts;
    out.min_clearance_m = gt->min_clearance_m;
  }
  out.final_state = toString(out.run.final_state);
  out.reason = out.run.reason;
  out.reached_goal = out.run.final_state == ExecState::Done;
  out.flight_time_s = out.run.end_s - out.run.takeoff_s;
  out.distance_m = trajectoryLength(out.run.trajectory, out.run.takeoff_s);
  std::vector<double> latency, request_latency, planner;
  for (const ReplanRecord& r : out.run.replans) {
    if (r.solved) {
      ++out.replans;
      latency.push_back(r.latency_ms);
      request_latency.push_back(r.request_latency_ms);
    }
    planner.push_back(r.planner_time_ms);
  }
  out.replan_failures = out.run.planner_failures;
  out.replan_latency_ms = percentiles(latency);
  out.request_latency_ms = percentiles(request_latency);
  out.planner_time_ms = percentiles(planner);
  Path3 flown;
  for (const auto& s : out.run.trajectory)
    if (s.t_s >= out.run.takeoff_s) flown.push_back(s.position);
  if (flown.size() >= 2 && out.run.target.size() >= 2) out.path_cost = pathCost(flown, out.run.target);
  // Commands per clock second while airborne.
  std::size_t n = 0;
  for (const auto& c : out.run.commands) n += c.t_s >= out.run.takeoff_s && c.t_s <= out.run.end_s;
  if (out.flight_time_s > 0) out.command_rate_hz = n / out.flight_time_s;
  return out;
}

}  // namespace mavplan::executive
