#pragma once
// The paper's trajectory estimator ("Trajectory Estimation"), as pure logic with no threads:
//   waypoints -> Eq. 1 split (no segment longer than split_distance_m) -> normalised quadratic
//   B-spline (Cox-de Boor, mavplan/bspline.hpp) -> T_target;
//   T_target = T_online (the window: points within replanning_distance_m along the path from
//   P_current) + T_rest; P_next = front of T_online, popped when |P_current - P_next| < delta_m;
//   every update checks T_online inside the avoid zone (obs_avoid_distance_m along the path
//   from P_current) against a map snapshot and, on a conflict, produces ONE replan request
//   (P_current -> end of T_online) until its result (T_projected, replacing T_online) or its
//   failure is reported back.
#include <mavplan/obstacle_query.hpp>

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

namespace mavplan::executive {

struct EstimatorConfig {
  double split_distance_m = 1.0;        // Eq. 1: longest segment of the split waypoints
  double replanning_distance_m = 10.0;  // length of the T_online window
  double delta_m = 0.6;                 // pop P_next when closer than this
  double obs_avoid_distance_m = 5.0;    // avoid zone along T_online checked each cycle
  int spline_degree = 2;                // the paper's quadratic (order-3) B-spline
  double spline_step_m = 0.5;           // sampling step of T_target along the spline
  RobotBody body = RobotBody::sphere(0.3);
  double safety_margin_m = 0.3;  // added to the body for the conflict check (replans keep it)
  // A vehicle already inside the margin (it drifted, or a mover's prediction reaches it) can
  // only leave it by crossing it: T_online's first margin_exit_m from P_current is checked with
  // the plain body until it first reaches a point clear of the margin. Without this the replan's
  // own exit hop is a conflict at 0 m, and the vehicle replans forever in place.
  double margin_exit_m = 1.5;
  // The avoid zone ends where T_online turns back (firstCusp): the vehicle comes to rest there,
  // and what follows is checked once it has turned. Set by the executive when space-time
  // retreats are on (motion.space_time_retreat): a retreat's way back passes where the vehicle
  // is now, and judged now by its schedule's early times there it is in conflict at once with
  // the very mover it retreats from. Not a mission key.
  bool avoid_zone_ends_at_cusp = false;
  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

// Eq. 1: between p1 and p2 further apart than `split_distance_m`, an intermediate point at
// split_distance_m from p1 in the direction (theta, phi) of p2 - p1 (spherical angles); repeated
// from the new point. The last piece of each segment is <= split_distance_m.
Path3 splitWaypoints(const Path3& waypoints, double split_distance_m);

// Reads waypoints from a CSV file of `x,y,z` rows (an optional header row of non-numbers is
// skipped; '#' starts a comment). Throws ConfigError naming file:line on bad rows.
Path3 readWaypointsCsv(const std::string& path);

// The index of the first vertex of `path` where it turns back on itself (its direction turns by
// more than min_turn_rad), or path.size() when it never does. A replan that retreats and comes
// back (space_time.hpp) has one; points past it revisit points before it.
std::size_t firstCusp(const Path3& path, double min_turn_rad = 2.0);

struct ReplanRequest {
  std::uint64_t id = 0;
  Vec3 start = Vec3::Zero();  // P_current when the conflict was found
  Vec3 goal = Vec3::Zero();   // end of T_online (moved along the path past occupied points)
  Path3 target;               // T_online from start to goal: the path the replan should hug
  Vec3 conflict_point = Vec3::Zero();
  double conflict_distance_m = 0.0;  // along the path from P_current to the first conflict
  // > 0: the planner gets at most this long (the space-time stage asks for a quick way round
  // when it has a slower timed plan at hand); 0: the replanner's own limit.
  double time_limit_s = 0.0;
};

struct EstimatorUpdate {
  std::size_t popped = 0;                // waypoints popped this update
  bool done = false;                     // T_online and T_rest are empty: goal reached
  bool conflict = false;                 // T_online blocked inside the avoid zone
  std::optional<ReplanRequest> request;  // set on the update that found a new conflict
  double conflict_distance_m = 0.0;      // when conflict
  // When conflict: the blocked stretch of T_online and whether it was checked with the plain
  // body (leaving the margin) rather than the inflated one; lets the caller name the cause.
  Vec3 conflict_from = Vec3::Zero(), conflict_to = Vec3::Zero();
  bool conflict_plain_body = false;
  std::string error;  // non-empty: the goal itself is blocked, no replan can help
};

class TrajectoryEstimator {
 public:
  TrajectoryEstimator(const Path3& waypoints, const EstimatorConfig& config);

  const EstimatorConfig& config() const { return config_; }
  const Path3& target() const { return target_; }  // T_target
  const std::deque<Vec3>& online() const { return online_; }
  const std::deque<Vec3>& rest() const { return rest_; }
  std::optional<Vec3> next() const;  // P_next
  bool finished() const { return online_.empty() && rest_.empty(); }
  bool replanPending() const { return pending_.has_value(); }
  std::optional<std::uint64_t> pendingId() const;
  // True when P_next is the last point of the whole trajectory (commands slow down for it).
  bool nextIsFinal() const { return rest_.empty() && online_.size() == 1; }
  // Remaining path length from `p` through T_online and T_rest.
  double distanceToGo(const Vec3& p) const;
  // The speed at `p` from which the vehicle can still follow the path ahead: at most
  // sqrt(max_lateral_accel / curvature) in turns, braking at max_accel for them and for the end
  // of the trajectory (v^2 = 2 a d), the braking for turns begun `turn_lead_s` early; looks as
  // far ahead as braking from max_speed takes. A `velocity` (zero: unknown) adds the turn from
  // the direction of travel onto the path (a new T_online may start at right angles to it).
  struct SpeedLimits {
    double max_speed_mps = 2.0;
    double max_accel_mps2 = 2.0;
    double max_lateral_accel_mps2 = 2.0;
    double turn_lead_s = 0.0;
  };
  double speedLimit(const Vec3& p, const SpeedLimits& limits, const Vec3& velocity = Vec3::Zero()) const;
  // Distance from `p` to the path being followed: the polyline through the last points passed
  // (popped, or dropped by a replan) and T_online, as far as `ahead_m` along T_online. NaN
  // before there is a path.
  double crossTrackError(const Vec3& p, double ahead_m) const;

  // One estimator cycle at P_current with the latest map snapshot (may be null: no map yet).
  // `goal_map` (optional): the map without the movers. A goal blocked in `snapshot` but free in
  // it is blocked by movers only, which a timed plan can wait out: the request goes ahead
  // (space_time.hpp) instead of failing with "the end of the trajectory is inside an obstacle".
  EstimatorUpdate update(const Vec3& p_current, const ObstacleQuery* snapshot,
                         const ObstacleQuery* goal_map = nullptr);

  // The planner's answer to request `id` (stale ids are ignored, returning false):
  // `projected` (smoothed, from the request start to its goal) replaces T_online, resampled so
  // no segment exceeds split_distance_m, with the points already behind `p_current` dropped.
  bool applyReplan(std::uint64_t id, const Path3& projected, const Vec3& p_current);
  // The planner failed or timed out: clears the request so the next update may ask again.
  bool replanFailed(std::uint64_t id);

 private:
  void refill(const Vec3& p_current);
  EstimatorConfig config_;
  Path3 target_;
  std::deque<Vec3> online_;
  std::deque<Vec3> rest_;
  void passed(const Vec3& q);
  // The last points of the path left behind, at least delta_m + 1 m of it: points are popped
  // up to delta_m before the vehicle reaches them, so the stretch it is on starts back there.
  std::deque<Vec3> passed_;
  std::optional<ReplanRequest> pending_;
  std::uint64_t next_id_ = 1;
};

}  // namespace mavplan::executive
