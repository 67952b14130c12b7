// Every framework setting of a mission file: key, member, unit, accepted range, meaning; and
// the config structs' validate(), which check those ranges plus the rules that tie settings
// together. The defaults are the structs' own (executive.hpp, replanner.hpp,
// trajectory_estimator.hpp, command_generator.hpp, motion_tracker.hpp).
#include <mavplan/executive/mission_settings.hpp>

#include <cmath>
#include <stdexcept>

namespace mavplan::executive {

namespace {
using E = EstimatorConfig;
using C = ControllerConfig;
using X = ExecutiveConfig;
using R = ReplannerConfig;
using M = MotionConfig;
constexpr double kInf = ConfigNode::kInf;
}  // namespace

const SettingTable<EstimatorConfig>& estimatorSettings() {
  static const SettingTable<E> table{
      {"split_distance_m", &E::split_distance_m, "m", 0.01, 1e4,
       "Eq. 1: longest segment after splitting the waypoints"},
      {"replanning_distance_m", &E::replanning_distance_m, "m", 0.1, 1e4,
       "length of the T_online window along the path"},
      {"delta_m", &E::delta_m, "m", 0.01, 100, "pop P_next when the vehicle is closer than this"},
      {"obs_avoid_distance_m", &E::obs_avoid_distance_m, "m", 0.1, 1e4,
       "the avoid zone: how far along T_online each cycle checks for obstacles (≤ replanning distance)"},
      {"spline_step_m", &E::spline_step_m, "m", 0.01, 100, "sampling step of the T_target B-spline"},
      {"spline_degree", &E::spline_degree, "", 1, 5, "the paper's quadratic (order 3) normalised B-spline"},
      {"safety_margin_m", &E::safety_margin_m, "m", 0.0, 100,
       "added to the body radius for conflict checks and replans"},
      {"margin_exit_m", &E::margin_exit_m, "m", 0.0, 100,
       "a vehicle already inside the margin (drifted, or a mover's prediction reaches it) can only leave by "
       "crossing it: this much of T_online from P_current is checked with the plain body until it first "
       "reaches a point clear of the margin (0: always the inflated body, which makes the replan's own exit "
       "hop a conflict at 0 m)"},
  };
  return table;
}

const SettingTable<ControllerConfig>& controllerSettings() {
  static const SettingTable<C> table{
      {"max_speed_mps", &C::max_speed_mps, "m/s", 0.01, 100, "speed limit of the velocity command"},
      {"max_accel_mps2", &C::max_accel_mps2, "m/s²", 0.01, 100,
       "change of the command per second; the braking for turns and the goal (v² = 2ad)"},
      {"max_lateral_accel_mps2", &C::max_lateral_accel_mps2, "m/s²", 0.01, 100,
       "turn speed cap: v² = a_lat / curvature of the path ahead (at most max_accel_mps2 is useful: the "
       "command's change per second also turns it)"},
      {"turn_lead_s", &C::turn_lead_s, "s", 0.0, 10,
       "the braking for a turn starts this much earlier: the command's ramp and the vehicle's response "
       "lag behind the speed limit"},
      {"max_yaw_rate_rps", &C::max_yaw_rate_rps, "rad/s", 0.01, 100,
       "yaw-rate limit; the yaw rate turns the vehicle to face its travel"},
      {"yaw_gain_per_s", &C::yaw_gain_per_s, "1/s", 0.01, 100,
       "yaw rate = gain × heading error, then limited"},
      {"command_rate_hz", &C::command_rate_hz, "Hz", 0.1, 1000,
       "the command thread's rate (the paper's 15 Hz), kept whatever the planner does"},
  };
  return table;
}

const SettingTable<ExecutiveConfig>& executiveSettings() {
  static const SettingTable<X> table{
      {"odometry_rate_hz", &X::odometry_rate_hz, "Hz", 0.1, 1000, "P_current update rate"},
      {"estimator_rate_hz", &X::estimator_rate_hz, "Hz", 0.1, 1000, "estimator cycles per second"},
      {"takeoff_altitude_m", &X::takeoff_altitude_m, "m", 0.01, 1e4, "take-off altitude",
       "first waypoint's z"},
      {"lock_step", &X::lock_step, "", -kInf, kInf,
       "true: one thread steps the simulator and the executive in a fixed order on simulated time, so a seed "
       "gives the same flight byte for byte (planning costs one estimator period, time limits become "
       "iteration budgets); needs a drone that can be stepped (`mavplan::SimDrone`); `mavplan fly "
       "--lock-step`"},
      {"keep_flying_while_replanning", &X::keep_flying_while_replanning, "", -kInf, kInf,
       "false: zero velocity while a replan is in flight (the paper); true: keep flying the old path while "
       "its "
       "first conflict is further than `keep_flying_min_distance_m`"},
      {"keep_flying_min_distance_m", &X::keep_flying_min_distance_m, "m", 0.01, 1e3, "see above"},
      {"fail_safe_distance_m", &X::fail_safe_distance_m, "m", 0.0, 100,
       "a mapped obstacle closer than this to the body: the fail-safe escape, the soonest way clear as the "
       "vehicle flies it; "
       "must be below `safety_margin_m` (planned paths keep that margin, so a larger fail-safe would fire on "
       "them)"},
      {"escape_speed_mps", &X::escape_speed_mps, "m/s", 0.01, 100,
       "speed of the fail-safe escape and the back-off (an escape along the vehicle's own motion keeps its "
       "own speed if higher, up to `controller.max_speed_mps`, where it can still stop clear)"},
      {"escape_timeout_s", &X::escape_timeout_s, "s", 0.1, 1e5,
       "an escape that has not cleared the obstacle after this long (boxed in) fails the mission; the "
       "vehicle "
       "hovers"},
      {"clearance_brake_mps2", &X::clearance_brake_mps2, "m/s²", 0.0, 100,
       "the speed toward the nearest mapped obstacle is capped so that braking at this deceleration stops "
       "the "
       "vehicle before it is `fail_safe_distance_m` away (speed past or away from it is not capped; floor "
       "0.2 m/s; 0: off). Below the controller's limit because the vehicle's response lags its commands"},
      {"evade_time_to_contact_s", &X::evade_time_to_contact_s, "s", 0.0, 100,
       "experimental: a mapped obstacle closing in faster than the vehicle's own speed explains, due to "
       "touch "
       "within this time, also triggers the escape (0: off)"},
      {"sensing_latency_s", &X::sensing_latency_s, "s", 0.0, 10,
       "allowance for a cloud's way into the map (perception pipeline + insertion), part of the reaction "
       "time of the speed cap (docs/reliability.md)"},
      {"odometry_jump_m", &X::odometry_jump_m, "m", 0.0, 1e3,
       "odometry jumping this far beyond what its velocity explains (re-localisation, a GPS glitch): hover "
       "for `odometry_jump_hold_s` while the map is rebuilt in the new frame (0: no check)"},
      {"odometry_jump_hold_s", &X::odometry_jump_hold_s, "s", 0.0, 60, "see above"},
      {"on_persistent_loss", &X::on_persistent_loss, "", -kInf, kInf,
       "`land` (where it is), `emergency` (the autopilot's emergency) or `hover`: what ends a mission whose "
       "odometry or clouds stay stale for `timeouts.loss_s`"},
      {"retry_delay_s", &X::retry_delay_s, "s", 0.001, 1e3,
       "hover this long after a failed replan before asking again"},
      {"max_consecutive_failures", &X::max_consecutive_failures, "", 1, 1e6, "then the mission fails"},
      {"backoff_after_failures", &X::backoff_after_failures, "", 0, 1e6,
       "every this many consecutive replan failures, back off along the flown path before retrying (0: "
       "never)"},
      {"backoff_s", &X::backoff_s, "s", 0.01, 1e3, "how long that back-off lasts (at `escape_speed_mps`)"},
  };
  return table;
}

const SettingTable<ReplannerConfig>& replannerSettings() {
  static const SettingTable<R> table{
      {"planner_time_limit_s", &R::time_limit_s, "s", 0.001, 1e3, "per replan"},
      {"planning_margin_m", &R::bounds_margin_m, "m", 0.0, 1e3,
       "the planning volume: the request's points ± this"},
      {"min_altitude_m", &R::min_altitude_m, "m", -1e4, 1e4,
       "floor of the planning volume; the perception pipeline removes the ground from the map, so the floor "
       "is "
       "what keeps replans off it (body + margin + tracking slack)"},
      {"max_altitude_m", &R::max_altitude_m, "m", -1e4, 1e9, "ceiling of the planning volume", "none"},
      {"vertical_margin_m", &R::vertical_margin_m, "m", 0.0, 1e3,
       "the planning volume reaches only this far above and below the replan's goal (on T_target) and its "
       "start: the lidar sees "
       "±15° and the instance map forgets what it no longer sees, so a path climbing over a trunk would pass "
       "its top unseen"},
      {"fallback_planner", &R::fallback_planner_id, "", -kInf, kInf,
       "registry id tried when the mission's planner fails a replan (same time limit, body and volume); "
       "`\"\"`: none"},
      {"primary_time_limit_s", &R::primary_time_limit_s, "s", 0.0, 1e3,
       "with a fallback planner: the mission's planner gets this much of `planner_time_limit_s` and the "
       "fallback the rest (0: each gets the whole limit)"},
      {"start_escape_m", &R::start_escape_m, "m", 0.0, 100,
       "a replan whose start lies inside the safety margin plans from the nearest point clear of it within "
       "this distance (a straight hop, free for the plain body, is prepended); 0: no hop. When the start "
       "(after the hop) or the goal is still inside the margin, the replan keeps half the margin if both fit "
       "it, else the plain body; the `replan` event gives the margin used"},
  };
  return table;
}

const SettingTable<MotionConfig>& motionSettings() {
  static const SettingTable<M> table{
      {"enabled", &M::enabled, "", -kInf, kInf, "false: the paper's behaviour",
       "true when the block is present"},
      {"voxel_m", &M::voxel_m, "m", 0.01, 10, "clustering grid (26-connected voxels)"},
      {"min_height_m", &M::min_height_m, "m", -1e4, 1e4, "points below are ground"},
      {"max_range_m", &M::max_range_m, "m", 0.1, 1e3, "points further from the sensor are not clustered"},
      {"max_cluster_extent_m", &M::max_cluster_extent_m, "m", 0.01, 100,
       "wider clusters (walls, merged trunks) are never movers"},
      {"vertical_link_m", &M::vertical_link_m, "m", 0.01, 100,
       "cells of adjacent columns up to this far apart vertically join one cluster (a lidar's rings on one "
       "trunk; voxel_m: 26-connected only)"},
      {"min_cluster_points", &M::min_cluster_points, "", 1, 1e6, "smaller clusters are noise"},
      {"fov_up_deg", &M::fov_up_deg, "deg", -90, 90,
       "top of the lidar's vertical field of view (VLP-16); set it to your sensor's"},
      {"fov_down_deg", &M::fov_down_deg, "deg", -90, 90, "bottom of that view"},
      {"fov_edge_deg", &M::fov_edge_deg, "deg", 0, 90,
       "a cluster reaching within this of the top (bottom) edge of that view may go on above (below) it: the "
       "mover's height is unbounded that way, so no replan tries to pass over (under) it"},
      {"association_gate_m", &M::association_gate_m, "m", 0.01, 100,
       "a cluster continues the nearest track (at its predicted position) within this"},
      {"velocity_window_s", &M::velocity_window_s, "s", 0.01, 100,
       "centroid history used for the velocity fit"},
      {"min_track_span_s", &M::min_track_span_s, "s", 0.01, 100,
       "history needed before a velocity is trusted"},
      {"turn_model", &M::turn_model, "", -kInf, kInf,
       "true: movers are predicted along arcs (constant turn rate and velocity, the rate fitted over "
       "turn_window_s); false: along straight lines"},
      {"turn_window_s", &M::turn_window_s, "s", 0.1, 100,
       "centroid history of the turn-rate fit (a quadratic through the centroids; needs half of it)"},
      {"max_turn_rate_rps", &M::max_turn_rate_rps, "rad/s", 0.0, 100,
       "fitted turn rates are clamped to this (a faster turn is more likely noise than motion)"},
      {"min_speed_mps", &M::min_speed_mps, "m/s", 0.001, 100,
       "slower tracks are static (the visible face of a trunk wobbles as the vehicle moves)"},
      {"max_speed_mps", &M::max_speed_mps, "m/s", 0.01, 1000,
       "faster tracks are wrong associations, ignored"},
      {"track_timeout_s", &M::track_timeout_s, "s", 0.01, 100, "a track unseen this long is dropped"},
      {"coast_s", &M::coast_s, "s", 0, 100,
       "... unless the lidar could not have seen it (its predicted position outside the lidar's vertical "
       "view, "
       "within blind_range_m, or behind or inside another cluster): then it is kept, predicted along its "
       "motion, "
       "this long after it was last seen (0: dropped at track_timeout_s like any other)"},
      {"blind_range_m", &M::blind_range_m, "m", 0, 100,
       "a mover predicted horizontally closer than this to the lidar (its surface) cannot be seen"},
      {"coast_spread_mps", &M::coast_spread_mps, "m/s", 0, 100,
       "a coasted mover's radius grows this much per second unseen"},
      {"inflation_m", &M::inflation_m, "m", 0.0, 100,
       "added to a mover's measured radius (the lidar sees one face)"},
      {"prediction_horizon_s", &M::prediction_horizon_s, "s", 0.01, 1000,
       "how far ahead movers are predicted"},
      {"early_slack_s", &M::early_slack_s, "s", 0.0, 1000,
       "a mover blocks a point from this long before the vehicle's earliest arrival (the mover may be slower "
       "than its fit)"},
      {"late_slack_s", &M::late_slack_s, "s", 0.0, 1000,
       "and until this long after it (the vehicle accelerates from a hover, turns, detours)"},
      {"slack_growth", &M::slack_growth, "s/s", 0.0, 0.99,
       "both slacks grow by this per second of arrival time (predictions get less certain further out)"},
      {"planning_speed_mps", &M::planning_speed_mps, "m/s", 0.01, 100,
       "vehicle speed assumed for arrival times", "`controller.max_speed_mps`"},
      {"plan_margin_m", &M::plan_margin_m, "m", 0.0, 100,
       "replans keep this much more from each predicted mover than the conflict check (hysteresis: a path "
       "grazing a prediction is in conflict again as soon as the mover moves on)"},
      {"evade_horizon_s", &M::evade_horizon_s, "s", 0.01, 100, "look-ahead of the evasion check"},
      {"evade_distance_m", &M::evade_distance_m, "m", 0.0, 100,
       "predicted body-to-mover gap that triggers evasion"},
      {"evade_speed_mps", &M::evade_speed_mps, "m/s", 0.01, 100, "escape speed",
       "`controller.max_speed_mps`"},
      {"evade_accel_mps2", &M::evade_accel_mps2, "m/s²", 0.01, 100,
       "the vehicle's acceleration when escape directions are scored: it reaches the escape speed from its "
       "current velocity, not at once, so fleeing along a mover's own line of motion scores as badly as it "
       "ends",
       "`controller.max_accel_mps2`"},
      {"space_time", &M::space_time, "", -kInf, kInf,
       "space-time replanning (a speed profile along a path free of the map that keeps clear of the movers: "
       "slow down, wait, pass behind): `first` before asking the planner whenever T_online is free of the "
       "map (only a mover blocks it) and after a planner failure, `fallback` only after a planner failure, "
       "`off` never (docs/space_time.md)"},
      {"space_time_margin_m", &M::space_time_margin_m, "m", 0.0, 100,
       "kept between the body and every predicted mover by a timed plan (above evade_distance_m, so a "
       "vehicle waiting where the plan says is not chased off by the evasion check)"},
      {"space_time_step_s", &M::space_time_step_s, "s", 0.02, 2,
       "time step of the profile search (rounded so max speed is a whole number of acceleration steps)"},
      {"space_time_max_s", &M::space_time_max_s, "s", 0.5, 120,
       "span of the profile search: the longest timed plan, waits included"},
      {"space_time_max_delay_s", &M::space_time_max_delay_s, "s", 0.0, 120,
       "`first` takes a timed plan at once when it reaches its path's end at most this much later than at "
       "full speed (a plan that stops short: going on when it ends); a longer wait asks the planner for a "
       "way round first and waits only if there is none"},
      {"space_time_detour_limit_s", &M::space_time_detour_limit_s, "s", 0.001, 100,
       "the planner's time limit for that way round (a timed plan is at hand: a long search only adds "
       "latency)"},
      {"space_time_retreat", &M::space_time_retreat, "", -kInf, kInf,
       "true: with no safe place to stand along the path (a mover coming down it), retreat along the "
       "flown trail or into a side pocket to a place clear of every mover's predicted sweep and wait "
       "there; a replan from there goes on once the mover has passed (needs `space_time` on)"},
      {"space_time_retreat_max_m", &M::space_time_retreat_max_m, "m", 0.5, 100,
       "the longest retreat along the flown trail (the trail holds the last 30 m)"},
      {"space_time_pocket_m", &M::space_time_pocket_m, "m", 0.0, 20,
       "a side pocket's offset to either side of the trail, reached at 45° going back (0: retreat along "
       "the trail only)"},
      {"space_time_retreat_detour_limit_s", &M::space_time_retreat_detour_limit_s, "s", 0.001, 100,
       "the planner's time limit for a way round when a retreat is at hand"},
  };
  return table;
}

const SettingTable<ExecutiveConfig>& timeoutSettings() {
  static const SettingTable<X> table{
      {"mission_s", &X::mission_timeout_s, "s", 0.1, 1e7, "from take-off; then the mission fails"},
      {"odometry_s", &X::odometry_timeout_s, "s", 0.001, 1e4, "no odometry this long: hover"},
      {"clouds_s", &X::cloud_timeout_s, "s", 0.001, 1e4, "no cloud this long: hover (blind)"},
      {"planner_s", &X::planner_timeout_s, "s (wall)", 0.001, 1e4,
       "a replan taking longer counts as failed: hover and retry"},
      {"first_odometry_s", &X::first_odometry_timeout_s, "s", 0.001, 1e4,
       "waiting for the drone's first odometry"},
      {"loss_s", &X::loss_timeout_s, "s", 0.001, 1e5,
       "odometry or clouds stale this long without a break: the mission fails and "
       "`executive.on_persistent_loss` "
       "says what the vehicle does"},
  };
  return table;
}

// ---- validation: the tables' ranges, then the rules between settings

void EstimatorConfig::validate() const {
  checkSettings(estimatorSettings(), *this, "estimator");
  if (obs_avoid_distance_m > replanning_distance_m)
    throw std::invalid_argument("estimator: obs_avoid_distance_m (" + std::to_string(obs_avoid_distance_m) +
                                ") must not exceed replanning_distance_m (" +
                                std::to_string(replanning_distance_m) + ")");
}

void ControllerConfig::validate() const {
  checkSettings(controllerSettings(), *this, "controller");
  if (!(std::isfinite(min_yaw_speed_mps) && min_yaw_speed_mps >= 0.0))  // not a mission key
    throw std::invalid_argument("controller: min_yaw_speed_mps must be >= 0");
}

void MotionConfig::validate() const {
  checkSettings(motionSettings(), *this, "motion");
  if (!(fov_down_deg < fov_up_deg)) throw std::invalid_argument("motion: need fov_down_deg < fov_up_deg");
  if (min_track_span_s > velocity_window_s)
    throw std::invalid_argument("motion: min_track_span_s must not exceed velocity_window_s");
  if (min_speed_mps >= max_speed_mps)
    throw std::invalid_argument("motion: min_speed_mps must be below max_speed_mps");
  if (space_time != "off" && space_time != "fallback" && space_time != "first")
    throw std::invalid_argument("motion: space_time must be off, fallback or first, not '" + space_time +
                                "'");
  if (space_time_retreat && space_time == "off")
    throw std::invalid_argument("motion: space_time_retreat needs space_time first or fallback, not off");
}

void ExecutiveConfig::validate() const {
  estimator.validate();
  controller.validate();
  motion.validate();
  checkSettings(executiveSettings(), *this, "executive");
  checkSettings(timeoutSettings(), *this, "timeouts");
  if (on_persistent_loss != "land" && on_persistent_loss != "emergency" && on_persistent_loss != "hover")
    throw std::invalid_argument("executive: on_persistent_loss must be land, emergency or hover, not '" +
                                on_persistent_loss + "'");
  // Planned paths keep safety_margin_m; a fail-safe at or above it would fire on them and loop.
  if (fail_safe_distance_m >= estimator.safety_margin_m && fail_safe_distance_m > 0.0)
    throw std::invalid_argument("executive: fail_safe_distance_m (" + std::to_string(fail_safe_distance_m) +
                                ") must be smaller than estimator.safety_margin_m (" +
                                std::to_string(estimator.safety_margin_m) + ")");
}

std::vector<std::string> settingsBlocks() {
  return {"estimator", "controller", "executive", "motion", "timeouts"};
}

std::string missionSettingsMarkdown(const std::string& block) {
  std::string rows;
  if (block == "estimator")
    rows = settingsRows(estimatorSettings());
  else if (block == "controller")
    rows = settingsRows(controllerSettings());
  else if (block == "executive")
    rows = settingsRows(executiveSettings()) + settingsRows(replannerSettings());
  else if (block == "motion")
    rows = settingsRows(motionSettings());
  else if (block == "timeouts")
    rows = settingsRows(timeoutSettings());
  else
    throw std::invalid_argument("no settings block '" + block + "'; blocks: " + joinList(settingsBlocks()));
  return kSettingsTableHeader + rows;
}

}  // namespace mavplan::executive
