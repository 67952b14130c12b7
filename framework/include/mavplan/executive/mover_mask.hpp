#pragma once
// The map without the points the tracked movers stand on now (and their short trail in the
// merged scans). A timed plan (speed_profile.hpp) may pass where a mover is now, because its
// schedule gets there after the mover has left; everything else of the map stays, and queries
// the map answers "free" are passed through untouched (masking only ever frees).
// Used by the space-time stage and the timed conflict check only: the fail-safe, the braking
// cap and every spatial plan keep seeing the unmasked map.
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/obstacle_query.hpp>

#include <vector>

namespace mavplan::executive {

// How far behind a mover its points may still be in the map: the merged scans' span (3 scans
// at 10 Hz, perception.yaml) with room to spare.
constexpr double kMoverTrailS = 0.4;

// `map` with every point within a mover's footprint at now_s masked: horizontally within its
// radius (its inflation, 0.3 m by default, covering the points) of the segment from where it was kMoverTrailS
// ago to where it is, between its z limits (one voxel wider). A static obstacle touching a mover is masked
// with it while it touches. Coasted movers (unseen in the latest scan) mask nothing.
ObstacleQueryPtr maskMovers(ObstacleQueryPtr map, std::vector<MovingObstacle> movers, double now_s);

}  // namespace mavplan::executive
