#pragma once
// The movers' predicted occupancy as an ObstacleQuery around a map snapshot (step 3 of
// motion_tracker.hpp): the conflict check and the planner see the map plus each mover swept
// over the times the vehicle could meet it.
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/obstacle_query.hpp>

#include <memory>
#include <vector>

namespace mavplan::executive {

class SpeedProfile;

// Horizontal distance from p to the segment a-b (z ignored).
double distanceToSegment2d(const Vec3& p, const Vec3& a, const Vec3& b);
// Horizontal distance between segments a0-a1 and b0-b1 (z ignored).
double segmentDistance2d(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1);

// Horizontal distance from p to the stretch m's centre sweeps from now_s + t0_s to now_s + t1_s.
double sweepDistance2d(const MovingObstacle& m, double now_s, double t0_s, double t1_s, const Vec3& p);

// `base` plus the movers' predicted occupancy as seen from the vehicle at `origin` at `now_s`.
// extra_margin_m widens every mover by that much from 1 m out (ramping in from zero at the
// origin, so the vehicle's own position is judged as the conflict check judges it).
// Arrival times are distance / planning_speed_mps from the origin, or, with `timed`, the times a
// space-time plan's schedule is at each point of its path (speed_profile.hpp).
ObstacleQueryPtr predictMovers(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, const Vec3& origin,
                               double now_s, const MotionConfig& config, double extra_margin_m = 0.0,
                               std::shared_ptr<const SpeedProfile> timed = nullptr);

}  // namespace mavplan::executive
