// Mission files and runMission(): plugins from the catalog, the perception pipeline, a planner
// registry replanner, the Executive; then the flight's measures from the executive's records
// and the simulator's ground truth.
#include <mavplan/executive/flight_record.hpp>
#include <mavplan/executive/mission.hpp>
#include <mavplan/executive/mission_settings.hpp>
#include <mavplan/executive/speed_cap.hpp>
#include <mavplan/limits.hpp>
#include <mavplan/path_metrics.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/registry.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>

namespace mavplan::executive {

namespace {

// Every block through its settings table (mission_settings.hpp); only the rules that tie
// settings together are written here.
void readEstimator(const ConfigNode& n, EstimatorConfig& c) {
  readSettings(n, estimatorSettings(), c);
  if (c.obs_avoid_distance_m > c.replanning_distance_m)
    n.fail("obs_avoid_distance_m must not exceed replanning_distance_m");
}

void readExecutive(const ConfigNode& n, ExecutiveConfig& c, ReplannerConfig& r) {
  readSettings(n, executiveSettings(), c, settingKeys(replannerSettings()));
  readSettings(n, replannerSettings(), r, settingKeys(executiveSettings()));
}

// Speeds (and the evasion's acceleration) not given follow the controller's limits (read before
// this block); a motion block means "on" unless it says otherwise.
void readMotion(const ConfigNode& n, MotionConfig& c, const ControllerConfig& controller) {
  c.enabled = true;
  c.planning_speed_mps = c.evade_speed_mps = controller.max_speed_mps;
  c.evade_accel_mps2 = controller.max_accel_mps2;
  readSettings(n, motionSettings(), c);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    n.fail(e.what());
  }
}

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec + 1e-6 * u.ru_stime.tv_usec;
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

MissionSpec loadMission(const std::string& path, std::shared_ptr<const PluginCatalog> catalog) {
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly({"name", "description", "drone", "map", "perception", "planner", "planners", "robot",
                  "estimator", "controller", "executive", "motion", "timeouts", "waypoints"});
  MissionSpec m;
  m.source = path;
  m.catalog = catalog ? std::move(catalog) : std::make_shared<const PluginCatalog>();
  m.name = root.getString("name", std::filesystem::path(path).stem().string());

  const ConfigNode drone = root.required("drone");
  drone.allowOnly({"type", "params"});
  m.drone_type = drone.required("type").asString();
  const PluginEntry& drone_entry = m.catalog->find(PluginKind::Drone, m.drone_type);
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
      readPluginParams(map.optional("params"), m.catalog->find(PluginKind::Map, m.map_type).cls->params);

  if (auto p = root.optional("perception")) {
    if (p->isScalar()) {
      const ConfigNode file = ConfigNode::loadFile(p->resolvePath(p->asString()));
      file.allowOnly({"perception"});
      m.perception = perception::readPipelineConfig(file.required("perception"));
    } else {
      m.perception = perception::readPipelineConfig(*p);
    }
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
  if (auto n = root.optional("controller")) readSettings(*n, controllerSettings(), m.executive.controller);
  if (auto n = root.optional("executive")) readExecutive(*n, m.executive, m.replanner);
  if (auto n = root.optional("motion")) readMotion(*n, m.executive.motion, m.executive.controller);
  if (auto n = root.optional("timeouts")) readSettings(*n, timeoutSettings(), m.executive);

  const ConfigNode wp = root.required("waypoints");
  if (wp.isMap()) {
    wp.allowOnly({"csv"});
    const ConfigNode csv = wp.required("csv");
    m.waypoints = readWaypointsCsv(csv.resolvePath(csv.asString()));
  } else {
    m.waypoints = wp.asVec3List();
    for (const Vec3& w : m.waypoints)
      if (!(w.cwiseAbs().maxCoeff() <= kMaxCoordinate_m))
        wp.fail("waypoints must be finite and within ±100 km");
  }
  if (m.waypoints.size() < 2) wp.fail("a mission needs at least two waypoints");
  // The estimator splits the path every split_distance_m and samples the spline every
  // spline_step_m: both held to a million points before anything is allocated.
  constexpr double kMaxPathPoints = 1e6;
  if (m.waypoints.size() > kMaxPathPoints) wp.fail("a mission may have at most 1,000,000 waypoints");
  double length_m = 0.0;
  for (std::size_t i = 1; i < m.waypoints.size(); ++i)
    length_m += (m.waypoints[i] - m.waypoints[i - 1]).norm();
  const EstimatorConfig& est = m.executive.estimator;
  if (length_m / std::min(est.split_distance_m, est.spline_step_m) > kMaxPathPoints)
    wp.fail("the " + std::to_string(length_m) + " m path at estimator split_distance_m " +
            std::to_string(est.split_distance_m) + " / spline_step_m " + std::to_string(est.spline_step_m) +
            " would be more than 1,000,000 points");
  try {
    m.executive.validate();
  } catch (const std::invalid_argument& e) {
    root.fail(e.what());
  }
  return m;
}

MissionResult runMission(const MissionSpec& spec, const MissionOptions& options) {
  // A spec built in code may carry no catalog: then one over the default search path.
  const std::shared_ptr<const PluginCatalog> owned =
      spec.catalog ? spec.catalog : std::make_shared<const PluginCatalog>();
  const PluginCatalog& catalog = *owned;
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
    if (options.speed) {
      // --speed is the drone's real_time_factor: held to that parameter's declared range (a NaN
      // or absurd factor would stall or race the simulated clock).
      for (const ParamSpec& p : catalog.find(PluginKind::Drone, spec.drone_type).cls->params)
        if (p.name == "real_time_factor" &&
            !(*options.speed >= p.min.value_or(0.0) && *options.speed <= p.max.value_or(1e300)))
          throw ConfigError("--speed " + detail::numberText(*options.speed) + ": " + spec.drone_type +
                            " runs at real_time_factor in [" + detail::numberText(p.min.value_or(0.0)) +
                            ", " + detail::numberText(p.max.value_or(1e300)) + "]");
      drone_params.set("real_time_factor", *options.speed);
    }
    out.speed = drone_params.getDouble("real_time_factor");
  }
  // A lock-step flight (executive.lock_step, --lock-step) steps the drone: one that can say so.
  const bool lock_step = options.lock_step || spec.executive.lock_step;
  if (lock_step) {
    bool steppable = false;
    for (const ParamSpec& p : catalog.find(PluginKind::Drone, spec.drone_type).cls->params)
      steppable = steppable || p.name == "lock_step";
    if (!steppable)
      throw ConfigError("lock-step flight: " + spec.drone_type +
                        " cannot be stepped (it has no lock_step parameter; mavplan::SimDrone has)");
    drone_params.set("lock_step", true);
  }
  const std::string map_type = options.map_type ? *options.map_type : spec.map_type;
  out.map_type = map_type;
  ParamValues map_params = spec.map_params;
  const PluginEntry& map_entry = catalog.find(PluginKind::Map, map_type);
  if (options.map_type && *options.map_type != spec.map_type)
    map_params = readPluginParams(std::nullopt, map_entry.cls->params);  // another type: its defaults

  auto registry = std::make_shared<const PlannerRegistry>(PlannerRegistry::fromFile(
      spec.planners_file.empty() ? PlannerRegistry::defaultFile() : spec.planners_file));
  ReplannerConfig rc = spec.replanner;
  if (options.planner) rc.planner_id = *options.planner;
  if (rc.planner_id.empty()) rc.planner_id = registry->defaultPlannerId();
  registry->planner(rc.planner_id);  // unknown id: ConfigError listing the ids
  if (!rc.fallback_planner_id.empty()) registry->planner(rc.fallback_planner_id);
  // Lock-step: time limits as iteration budgets, so a replan's answer is the machine's no more.
  // 20,000 per second is about what OMPL's RRT planners manage on the forest maps.
  if (lock_step && rc.iterations_per_s <= 0.0) rc.iterations_per_s = 20000.0;
  out.planner_id = rc.planner_id;

  std::shared_ptr<DroneInterface> drone =
      makeDrone(catalog.find(PluginKind::Drone, spec.drone_type), drone_params);
  std::shared_ptr<ObstacleMap> map = makeMap(map_entry, map_params);

  CloudProcessor processor = transformToWorld;
  if (spec.perception) {
    auto pipeline = std::make_shared<perception::CloudPipeline>(*spec.perception);
    // Only the cloud thread calls the processor, so the pipeline has one owner.
    processor = [pipeline](const PointCloud& cloud, const Pose& pose) {
      return pipeline->process(cloud, pose).cloud;
    };
  }

  // No config may fly faster than the vehicle can stop inside what it has seen (speed_cap.hpp).
  ExecutiveConfig executive = spec.executive;
  executive.lock_step = lock_step;
  const SpeedCap cap = safeSpeedCap(
      executive, drone->sensingLimits(),
      spec.perception ? spec.perception->obs_avoid_distance_m : std::numeric_limits<double>::infinity());
  out.safe_speed_mps = cap.cap_mps;
  out.warnings = applySpeedCap(executive, cap);
  if (options.warn)
    for (const std::string& w : out.warnings) options.warn(w);

  Executive exec(drone, map, spec.waypoints, executive, makeRegistryReplanner(registry, rc), processor);
  if (options.progress) exec.setProgressCallback(options.progress);
  std::shared_ptr<StreamingFlightRecord> record;
  if (!options.record_dir.empty()) {
    record = std::make_shared<StreamingFlightRecord>(options.record_dir);
    exec.setRecordSink(record);
  }
  // A simulator knows where its movers really go: score the tracker's predictions against it.
  std::shared_ptr<PredictionScorer> scorer;
  const auto* truth = dynamic_cast<const SimulationTruth*>(drone.get());
  if (truth && executive.motion.enabled && !truth->moverCentersAt(0.0).empty()) {
    scorer =
        std::make_shared<PredictionScorer>([drone, truth](double t_s) { return truth->moverCentersAt(t_s); });
    exec.setMoverObserver([scorer](const std::vector<MovingObstacle>& movers) { scorer->observe(movers); });
  }
  // The interrupt flag (set by a signal handler, which can do nothing else safely) is watched
  // apart from the flight's own threads, so it ends the flight in any state.
  std::atomic<bool> landed{false};
  std::thread watcher;
  if (options.interrupt)
    watcher = std::thread([&] {
      while (!landed.load()) {
        if (options.interrupt->load()) {
          exec.requestStop();
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  const double cpu_before_s = processCpuSeconds();
  out.run = exec.run();
  out.process_cpu_s = processCpuSeconds() - cpu_before_s;
  landed = true;
  out.drone_counters = drone->counters();
  if (watcher.joinable()) watcher.join();
  if (scorer) out.prediction = scorer->score();
  if (truth) {  // a simulator
    out.sketch = truth->worldSketch();
    const GroundTruth gt = truth->groundTruth();
    out.collisions = gt.collisions;
    out.contacts = gt.contacts;
    out.min_clearance_m = gt.min_clearance_m;
  }
  out.final_state = toString(out.run.final_state);
  out.reason = out.run.reason;
  out.reached_goal = out.run.final_state == ExecState::Done;
  out.flight_time_s = out.run.end_s - out.run.takeoff_s;
  std::size_t airborne_commands = 0;
  if (record) {
    StreamingFlightRecord::Totals totals = record->totals();
    out.record_streamed = true;
    out.run.trajectory = std::move(totals.flown);
    out.distance_m = totals.airborne_distance_m;
    out.estimator_cycle_ms = totals.cycle_ms;
    out.cross_track_m = totals.cross_track_m;
    airborne_commands = totals.airborne_commands;
  } else {
    out.distance_m = trajectoryLength(out.run.trajectory, out.run.takeoff_s);
    std::vector<double> cycle_ms;
    cycle_ms.reserve(out.run.cycles.size());
    std::vector<double> cross_track;  // NaN outside Following: percentiles() skips it
    for (const auto& c : out.run.cycles)
      cycle_ms.push_back(c.wall_ms), cross_track.push_back(c.cross_track_m);
    out.estimator_cycle_ms = percentiles(std::move(cycle_ms));
    out.cross_track_m = percentiles(std::move(cross_track));
    for (const auto& c : out.run.commands)
      airborne_commands += c.t_s >= out.run.takeoff_s && c.t_s <= out.run.end_s;
  }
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
  if (out.flight_time_s > 0) out.command_rate_hz = airborne_commands / out.flight_time_s;
  return out;
}

}  // namespace mavplan::executive
