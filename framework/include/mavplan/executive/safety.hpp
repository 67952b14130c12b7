#pragma once
// The executive's safety layer as pure functions (no threads, no state of their own): the
// watchdog, the braking-distance speed cap, the escape target, the closing-in test and the
// evasion of tracked movers. The estimator thread applies them every cycle.
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/obstacle_query.hpp>

#include <deque>
#include <limits>
#include <optional>

namespace mavplan::executive {

class SpeedProfile;  // speed_profile.hpp

struct ExecutiveConfig;

// Most severe first: fail-safe, stale odometry, an odometry jump being waited out, stale
// clouds, planner timeout.
enum class WatchdogVerdict { Ok, StaleOdometry, StaleClouds, PlannerTimeout, FailSafe, OdometryJump };
const char* toString(WatchdogVerdict verdict);

struct WatchdogInput {
  double now_s = 0.0;
  double last_odometry_s = -1e300;
  double last_cloud_s = -1e300;
  bool replan_pending = false;
  double replan_wall_age_s = 0.0;
  double clearance_m = std::numeric_limits<double>::infinity();  // mapped obstacles to the body
  double jump_hold_until_s = -1e300;  // an odometry jump was seen: distrust it until then
};

// Whether odometry moved from `before` to `after` by more than `limit_m` beyond what their
// velocities explain (a localisation jump: re-localisation, a GPS glitch). limit 0: never.
bool odometryJumped(const Vec3& before_p, const Vec3& before_v, double before_s, const Vec3& after_p,
                    const Vec3& after_v, double after_s, double limit_m);
WatchdogVerdict checkWatchdog(const WatchdogInput& input, const ExecutiveConfig& config);

// The fastest a vehicle at p may head toward `next` and still stop, braking at brake_mps2,
// before the nearest obstacle in `mapped` is fail_safe_distance_m from `body` (infinity: no
// cap). Only the heading's component toward that obstacle counts: flying past or away from it
// is not capped; floor 0.2 m/s. A path planned with the margin rarely needs it; a vehicle that
// had to plan from inside the margin, or drifts, does.
double brakingSpeedLimit(const Vec3& p, const Vec3& next, const ObstacleQuery& mapped, const RobotBody& body,
                         double fail_safe_distance_m, double brake_mps2);

// Where to back away to from p: back along the flown path (known free, and for an obstacle
// crossing the path, across its motion rather than ahead of it), bent away from the nearest
// obstacle of `mapped` (may be null), 1 m out. None when there is no direction to go.
// `flown`: recent positions, oldest first.
std::optional<Vec3> escapeTarget(const Vec3& p, const ObstacleQuery* mapped, const std::deque<Vec3>& flown);

// The 1 m step of an escape or back-off: escapeTarget's point if the way there is free for
// `body` (or at least ends further from the obstacles: a vehicle already touching one has no
// free segment), else the best of 1 m steps in 16 horizontal and 8 upward directions by
// clearance at the end (never down: the ground is not in the map). None when no step is free
// or improves: hold. Flown at the escape speed.
std::optional<Vec3> chooseEscape(const Vec3& p, const ObstacleQuery* mapped, const std::deque<Vec3>& flown,
                                 const RobotBody& body);

// How the vehicle answers a fail-safe escape command, for judging escape directions by the
// way it flies them rather than by where a 1 m step ends. The latter sent a vehicle caught in
// a gap between two trunks back and forth across it for 2-3 s. Going on out of the gap takes
// about 1 s (lock-step campaign, four flights, docs/campaign.md).
struct EscapeMotion {
  Vec3 velocity_mps = Vec3::Zero();  // the vehicle's, now
  double speed_mps = 0.5;            // ExecutiveConfig::escape_speed_mps
  double max_speed_mps = 2.0;        // ControllerConfig::max_speed_mps
  double accel_mps2 = 2.0;           // ControllerConfig::max_accel_mps2
  // The vehicle keeps its velocity this long before it answers: up to one estimator cycle and
  // one command period (0.12 s at 20 and 15 Hz) and the autopilot's own response (the
  // simulator's vehicle: a first-order lag of 0.25 s), 0.37 s in all.
  double response_lag_s = 0.37;
  double clear_m = 0.4;      // escapeClearM: the clearance that ends the escape
  double fail_safe_m = 0.2;  // ExecutiveConfig::fail_safe_distance_m: kept while stopping
  double horizon_s = 4.0;    // at least; longer when stopping from max_speed_mps needs it
};
struct EscapeStep {
  Vec3 target = Vec3::Zero();  // 1 m out
  double speed_mps = 0.0;      // to fly toward it at
};
// The fail-safe escape. The response lag is flown first, the same for every direction; if the
// vehicle touches the map in it or is clear at its end, the 1 m rule decides. Otherwise each
// of the 1 m rule's directions, escapeTarget's and the vehicle's own is flown on in simulation:
//   - from the vehicle's velocity, turning toward the escape speed at the controller's
//     acceleration;
//   - along the vehicle's own motion, at its own speed along that direction when higher, up to
//     max_speed_mps: a vehicle caught in a gap it was flying through goes on out of it rather
//     than braking inside it and crawling out;
//   - once clear, the lag again and then braking to a stop, keeping fail_safe_m: the hover
//     that follows, or room to stop at least.
// Every step is checked as a segment free for `body`, and the run never comes more than 0.1 m
// closer to the map than at the end of the lag. Of the directions clear within 0.1 s of the
// soonest, those needing about the least change of velocity (within a quarter of the escape
// speed) are kept, and of those the one nearest escapeTarget's direction is taken. With none,
// the 1 m rule at the escape speed.
std::optional<EscapeStep> chooseEscape(const Vec3& p, const ObstacleQuery* mapped,
                                       const std::deque<Vec3>& flown, const RobotBody& body,
                                       const EscapeMotion& motion);

// The clearance from mapped obstacles at which a fail-safe escape is over: 1.5 x
// fail_safe_distance_m + 0.1 m, room enough that the replan from there does not start inside it.
double escapeClearM(const ExecutiveConfig& config);

// A mapped obstacle closing in faster than the vehicle's own speed explains (a mover the
// tracker missed), due to touch within time_to_contact_s: clearance went from
// last_clearance_m (dt_s ago) to clearance_m.
bool closingIn(double last_clearance_m, double clearance_m, double dt_s, double own_speed_mps,
               double time_to_contact_s);

struct EvasionDecision {
  bool evade = false;
  Vec3 direction = Vec3::Zero();  // unit, horizontal
  int mover_id = 0;
  double time_to_closest_s = 0.0;
  // Body surface to mover surface at the closest approach, over the movers still closing in (a
  // mover whose closest approach is now, not touching, is moving away and does not count).
  double predicted_gap_m = 0.0;
  // `direction` is clear of the map for the plain body only: no direction was for the body
  // plus the margin, and this one keeps at least 0.2 m more room from the movers than braking
  // to a hover.
  bool plain_body = false;
};
// Vehicle at `p` with velocity `velocity_mps`; `map` (may be null) vetoes escape directions
// blocked, for the body plus map_margin_m, from 0.4 m out (the mover's own mapped points sit
// beside the body) to max(0.5 m, the distance the escape covers in 1 s). When the margin
// blocks every direction, the plain body is tried (plain_body) before the zero direction (hold).
// The threat is judged along the vehicle's constant velocity or, with `schedule` (a timed plan
// the vehicle keeps: space_time.hpp), along the positions its schedule holds: a vehicle braking
// to wait for a mover is not chased off by a straight-line extrapolation of its approach.
EvasionDecision chooseEvasion(const Vec3& p, const Vec3& velocity_mps,
                              const std::vector<MovingObstacle>& movers, double now_s, const RobotBody& body,
                              const ObstacleQuery* map, const MotionConfig& config, double map_margin_m = 0.0,
                              const SpeedProfile* schedule = nullptr);

}  // namespace mavplan::executive
