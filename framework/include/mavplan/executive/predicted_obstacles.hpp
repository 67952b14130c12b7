#pragma once
// The movers' predicted occupancy as an ObstacleQuery around a map snapshot (step 3 of
// motion_tracker.hpp): the conflict check and the planner see the map plus each mover swept
// over the times the vehicle could meet it.
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/obstacle_query.hpp>

#include <vector>

namespace mavplan::executive {

// Horizontal distance from p to the segment a-b (z ignored).
double distanceToSegment2d(const Vec3& p, const Vec3& a, const Vec3& b);
// Horizontal distance between segments a0-a1 and b0-b1 (z ignored).
double segmentDistance2d(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1);

// `base` plus the movers' predicted occupancy as seen from the vehicle at `origin` at `now_s`.
// extra_margin_m widens every mover by that much from 1 m out (ramping in from zero at the
// origin, so the vehicle's own position is judged as the conflict check judges it).
ObstacleQueryPtr predictMovers(ObstacleQueryPtr base, std::vector<MovingObstacle> movers, const Vec3& origin,
                               double now_s, const MotionConfig& config, double extra_margin_m = 0.0);

}  // namespace mavplan::executive
