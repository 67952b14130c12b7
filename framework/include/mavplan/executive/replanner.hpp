#pragma once
// The planner thread's work: one replan request on one map snapshot, with a planner instance
// from the registry (any planner id of config/planners.yaml), smoothed as that instance says.
#include <mavplan/executive/executive.hpp>

#include <memory>
#include <mutex>
#include <set>
#include <string>

namespace mavplan {
class PlannerRegistry;
}

namespace mavplan::executive {

struct ReplannerConfig {
  std::string planner_id;     // empty: the registry's default planner
  double time_limit_s = 0.5;  // per replan
  RobotBody body = RobotBody::sphere(0.3);
  double safety_margin_m = 0.3;  // the body is inflated by this for planning
  double bounds_margin_m = 4.0;  // planning volume: the request's points +- this
  // ... but vertically only this much above and below the goal (on T_target), and the start: a
  // lidar sees ±15° (VLP-16) and the instance map forgets what it no longer sees, so a path
  // climbing over a trunk passes its top unseen (the RRT-Connect fallback flying forest_moving
  // alone hit two of 15 flights that way; measured from T_online's points, replans ratcheted up).
  double vertical_margin_m = 1.0;
  // Planning volume floor. Perception removes the ground from the map, so nothing else keeps
  // replans off it: 1 m = body (0.3) + safety margin (0.3) + tracking slack (a 0.5 m floor let
  // a dive to it end 0.3 m up, touching the ground, in one of 20 forest_moving flights).
  double min_altitude_m = 1.0;
  double max_altitude_m = 1e9;  // and ceiling
  // Tried when planner_id fails (empty: none). Same body, same volume.
  std::string fallback_planner_id = "rrtconnect";
  // With a fallback: planner_id gets this much of time_limit_s and the fallback the rest, so a
  // query the primary planner is slow on costs little more than this before the fallback takes
  // over (0: the primary gets all of time_limit_s, the fallback time_limit_s again).
  double primary_time_limit_s = 0.0;
  // A start inside the inflated body's margin is moved to the nearest point clear of it within
  // this distance (0: off, plan with the plain body instead), and the hop prepended to the path.
  double start_escape_m = 1.0;
  // > 0: each planner's time limit becomes an iteration budget of time limit x this (the
  // planner stops after that many checks of its termination condition), so its answer does not
  // depend on the machine's speed: lock-step flights. 0: wall-clock limits.
  double iterations_per_s = 0.0;
};

// Planner ids that missed their hard deadline: not asked again by this replanner (each late
// call keeps a thread busy for good, deadline.hpp). Thread-safe.
class PlannerQuarantine {
 public:
  bool contains(const std::string& id) const;
  void add(const std::string& id);

 private:
  mutable std::mutex mutex_;
  std::set<std::string> ids_;
};

// Plans request.start -> request.goal on `snapshot` (the body inflated by the safety margin,
// falling back to the plain body when the start or goal sits inside the margin), with
// request.target as the target trajectory. Every path is checked (path_check.hpp) against the
// snapshot with the body it was planned with before it is returned; a planner that throws,
// returns a defective path or misses its hard deadline (plannerHardDeadlineS) fails, and the fallback planner
// runs. Quarantined planners (when `quarantine` is given) are skipped, late ones added to it. Not thread-safe
// per call site only in that OMPL's global RNG is shared; one planner thread uses it.
ReplanOutcome replanOnSnapshot(std::shared_ptr<const PlannerRegistry> registry, const ReplannerConfig& config,
                               const ReplanRequest& request, const ObstacleQueryPtr& snapshot,
                               PlannerQuarantine* quarantine = nullptr);

Replanner makeRegistryReplanner(std::shared_ptr<const PlannerRegistry> registry, ReplannerConfig config);

}  // namespace mavplan::executive
