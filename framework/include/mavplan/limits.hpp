#pragma once
// The largest world mavplan accepts, so a typo (1e18 for 18) is an error naming the key instead
// of an allocation of exabytes, a ray tracer's assertion or a planner that never finishes.
// 100 km is far beyond any MAV mission, and at 0.1 mm keeps voxel keys and float coordinates
// exact enough.
namespace mavplan {

inline constexpr double kMaxCoordinate_m = 1e5;  // |x|, |y|, |z| of bounds, obstacles, waypoints
inline constexpr double kMaxSize_m = 1e5;        // an obstacle's size, radius or height

}  // namespace mavplan
