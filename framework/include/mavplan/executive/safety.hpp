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

// The escape actually flown: escapeTarget's point if the way there is free for `body` (or at
// least ends further from the obstacles: a vehicle already touching one has no free segment),
// else the best of 1 m steps in 16 horizontal and 8 upward directions by clearance at the end
// (never down: the ground is not in the map). None when no step is free or improves: hold.
//
// With `motion` and the vehicle inside escapeClearM, each of those directions (and escapeTarget's)
// is flown in simulation the way the controller flies the command: from the vehicle's velocity,
// turning toward escapeSpeed at its acceleration. The one that gets clear soonest is taken,
// among those never coming more than 0.1 m closer to the map than now (nor touching it); within
// 0.1 s of the soonest, the one nearest escapeTarget's direction. None gets clear within the
// horizon: the rule above. Judging a direction only by where a 1 m step ends sent a vehicle
// caught in a gap between two trunks back and forth across it, 2-3 s in the fail-safe, where
// going on out of the gap takes about 1 s (lock-step campaign, four flights, docs/campaign.md).
struct EscapeMotion {
  Vec3 velocity_mps = Vec3::Zero();
  double speed_mps = 0.5;   // ExecutiveConfig::escape_speed_mps
  double accel_mps2 = 2.0;  // ControllerConfig::max_accel_mps2
  double clear_m = 0.4;     // escapeClearM: the clearance that ends the escape
  double horizon_s = 3.0;
};
// The speed an escape in unit direction `dir` is flown at: the escape speed, or the vehicle's
// own speed along `dir` when that is higher (a vehicle caught in a gap it was flying through
// goes on out of it rather than braking inside it and crawling out).
double escapeSpeed(const EscapeMotion& motion, const Vec3& dir);
std::optional<Vec3> chooseEscape(const Vec3& p, const ObstacleQuery* mapped, const std::deque<Vec3>& flown,
                                 const RobotBody& body, const EscapeMotion* motion = nullptr);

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
