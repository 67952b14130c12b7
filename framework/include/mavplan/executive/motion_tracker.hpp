#pragma once
// Motion awareness for the replanning executive (pure logic, no threads). This header: the
// settings and steps 1-2; step 3 is predicted_obstacles.hpp, step 4 safety.hpp (evasion).
//   1. clusterPoints(): one lidar scan in the world frame -> compact clusters (voxel grid,
//      26-connected components; the ground and wide clusters such as walls are dropped);
//   2. MotionTracker: clusters of consecutive scans associated by nearest centroid; a track's
//      velocity is the least-squares slope of its centroid over the last velocity_window_s, and
//      a track moving faster than min_speed_mps is a mover. A cluster covering the predicted
//      centres of a mover and a static track is the two merged (a mover passing a trunk): both
//      count as seen and keep their own histories (the mover is coasted), up to coast_s;
//   3. predictMovers(): wraps a map snapshot so each mover also occupies the stretch it will
//      sweep around the time the vehicle could get there (arrival time = distance from the
//      vehicle / planning speed, with a slack that grows with the arrival time, up to
//      prediction_horizon_s). A segment is timed piece by piece along its length, not as one
//      block: a path crossing a mover's line after it has passed is free. The estimator's
//      conflict check and the planner's validity check both use this wrapped snapshot;
//   4. chooseEvasion(): a mover due to come closer than evade_distance_m within evade_horizon_s
//      -> the escape direction (in the horizontal plane) that keeps the most distance from every
//      mover over the horizon while staying free in the map.
// The paper treats every obstacle as static; MotionConfig::enabled = false keeps that.
#include <mavplan/map.hpp>
#include <mavplan/obstacle_query.hpp>

#include <deque>
#include <memory>
#include <optional>
#include <vector>

namespace mavplan::executive {

struct MotionConfig {
  bool enabled = false;               // false: the paper's static-obstacle behaviour
  double voxel_m = 0.3;               // clustering grid
  double min_height_m = 0.4;          // points below are ground
  double max_range_m = 15.0;          // points further from the sensor are ignored
  double max_cluster_extent_m = 2.0;  // wider clusters (walls, merged trunks) are static
  // Cells of horizontally adjacent columns join one cluster up to this far apart vertically
  // (centre to centre). A 16-ring lidar's rings are 2 deg apart, 0.35 m on a trunk 10 m away:
  // with plain 26-connectivity every trunk was split into bands, a track jumping from band to
  // band, and their jitter made 150-170 trunk tracks "movers" per forest flight (phantoms,
  // prediction_score.hpp). voxel_m: plain 26-connectivity.
  double vertical_link_m = 0.9;
  int min_cluster_points = 3;  // fewer: noise
  // The lidar's vertical field of view (VLP-16: +-15 deg). A cluster reaching within
  // fov_edge_deg of its top (bottom) edge may go on above (below) what the lidar sees: its
  // height is then unbounded that way (a vehicle planned to pass over a pole's seen top, 1.3 m
  // below its real one, touched it).
  double fov_up_deg = 15.0;
  double fov_down_deg = -15.0;
  double fov_edge_deg = 2.5;        // about one ring spacing plus a margin
  double association_gate_m = 1.0;  // a cluster joins the nearest predicted track within this
  double velocity_window_s = 0.6;   // centroid history used for the velocity fit
  // Turning movers (constant turn rate and velocity, CTRV): the turn rate is fitted over the
  // last turn_window_s (a quadratic through the centroids: rate = (v x a)_z / |v|^2), clamped
  // to max_turn_rate_rps; movers are predicted along that arc. false: straight lines.
  bool turn_model = true;
  double turn_window_s = 1.5;
  double max_turn_rate_rps = 1.5;
  double min_track_span_s = 0.3;  // history needed before a velocity is trusted
  double min_speed_mps = 0.35;    // slower tracks are static (viewpoint wobble of trunks)
  double max_speed_mps = 6.0;     // faster: a wrong association, ignored
  double track_timeout_s = 0.6;   // a track unseen this long is dropped
  // ... unless the lidar could not have seen it: a mover whose predicted position is in the
  // lidar's blind zone (outside its vertical view, or within blind_range_m) or behind or inside
  // another cluster (an occluding trunk, a trunk it merged with) is kept this long after it was
  // last seen (at least track_timeout_s), predicted along its motion, its radius growing by
  // coast_spread_mps. Dropping it
  // at track_timeout_s forgot a crossing mover that merged with a trunk and then passed under
  // the vehicle, below the lidar's view, into it (occluded seed 0).
  double coast_s = 2.0;
  double blind_range_m = 0.5;         // horizontally closer than this (surface) the lidar sees nothing
  double coast_spread_mps = 0.3;      // the radius of a coasted mover grows this much per s unseen
  double inflation_m = 0.3;           // added to a mover's radius (lidar sees only one face)
  double prediction_horizon_s = 3.0;  // how far ahead movers are predicted
  // A point at horizontal distance d is reached at t = d / planning_speed_mps at the earliest;
  // a mover blocks it over [t - early_slack_s - slack_growth t, t + late_slack_s + slack_growth t].
  // Late: the vehicle accelerates from a hover, turns and detours (its path is longer than d);
  // early: the mover may be slower than its fitted velocity. Both grow with t because the
  // prediction and the vehicle's timing get less certain the further out they are.
  double early_slack_s = 0.2;
  double late_slack_s = 0.5;
  double slack_growth = 0.3;        // s of slack per s of arrival time, on each side
  double planning_speed_mps = 1.5;  // vehicle speed assumed for arrival times
  // Replans keep this much more from each predicted mover than the conflict check asks for
  // (hysteresis: a new path grazing a prediction conflicts again at the next check), from 1 m
  // out; ramped in from zero at the vehicle, whose own position must not become "occupied".
  double plan_margin_m = 0.2;
  double evade_horizon_s = 2.0;   // look-ahead of the evasion check
  double evade_distance_m = 0.5;  // predicted body-to-mover gap that triggers evasion
  double evade_speed_mps = 1.5;   // escape speed
  // The vehicle's acceleration when scoring escape directions: it reaches the escape speed from
  // its current velocity, it is not there at once (a mover as fast as the escape catches a
  // vehicle that only starts to flee along its line of motion).
  double evade_accel_mps2 = 2.0;
  // Space-time replanning (speed_profile.hpp): a speed profile along a path that is free of the
  // map keeps clear of the movers by timing (slow down, wait, pass behind). "first" (default):
  // whenever T_online itself is free of the map (only a mover's prediction blocks it), before
  // asking the planner, and again after a planner failure on a path planned round the map alone;
  // "fallback": only after a planner failure; "off": never. "first" because over forest_moving
  // seeds 1-5 it left no replan failed and every flight's replan latency p99 under 6 ms, where
  // "off" and "fallback" each had a flight with a 1 s p99 (docs/space_time.md).
  std::string space_time = "first";
  // Kept between the body and every predicted mover by a timed plan: above evade_distance_m, so
  // a vehicle waiting where the plan says is not chased off by the evasion check.
  double space_time_margin_m = 0.6;
  double space_time_step_s = 0.2;  // the profile search's time step
  double space_time_max_s = 10.0;  // its span: the longest plan, waits included
  // "first" takes a timed plan at once when it gets to its path's end at most this much later
  // than flying it at full speed (a plan that stops short: going on at once when it ends); a
  // longer wait asks the planner for a way round first, and waits only if there is none. 2 s:
  // over forest_moving seeds 0-19 (lock-step) the shortest flights and fewest failed replans
  // of 0 s, 2 s and "always wait" (docs/space_time.md).
  double space_time_max_delay_s = 2.0;
  // ... and gives the planner at most this long for it: with a timed plan at hand, a slow search
  // for a way round only adds latency (a failed attempt used to cost the full time limit).
  double space_time_detour_limit_s = 0.02;
  // With no safe place to stand along the path (a mover coming down a corridor, or head-on
  // along it), the stage times a retreat instead: back along the flown trail, or into a side
  // pocket off it, to a place clear of every mover's predicted sweep, where the vehicle waits;
  // a replan from there takes it on once the mover has passed (space_time.hpp). Off by default
  // until a campaign A/B has judged it (docs/space_time.md).
  bool space_time_retreat = false;
  double space_time_retreat_max_m = 15.0;  // the longest retreat along the trail (it holds 30 m)
  // A side pocket's offset to either side of the trail, reached at 45° going back (0: the
  // trail only). 3 m clears a mover on the route: its offset, radius, the body and the margin.
  double space_time_pocket_m = 3.0;
  // The planner's time limit for a way round when a retreat is at hand (a failed search is
  // latency added to the retreat).
  double space_time_retreat_detour_limit_s = 0.005;
  void validate() const;  // std::invalid_argument naming the bad field
};

struct Cluster {
  Vec3 centroid = Vec3::Zero();
  double radius_m = 0.0;            // horizontal, centroid to the furthest point
  double z_min = 0.0, z_max = 0.0;  // +-infinity: it reaches the edge of the lidar's view
  std::size_t points = 0;
};

// Compact clusters of one scan (world frame), seen from `sensor`.
std::vector<Cluster> clusterPoints(const std::vector<Eigen::Vector3f>& points, const Vec3& sensor,
                                   const MotionConfig& config);

struct MovingObstacle {
  int id = 0;
  Vec3 center = Vec3::Zero();  // at stamp_s
  Vec3 velocity_mps = Vec3::Zero();
  double radius_m = 0.0;  // horizontal, inflation included
  double z_min = 0.0, z_max = 0.0;
  double stamp_s = 0.0;
  double yaw_rate_rps = 0.0;  // the velocity turns at this rate about +z (CTRV); 0: a straight line
  bool coasted = false;       // not in the latest scan: predicted from stamp_s (MotionConfig::coast_s)
  // Where the centre is at t_s: along the arc the velocity turns through (horizontal), or the line.
  Vec3 centerAt(double t_s) const;
};

class MotionTracker {
 public:
  explicit MotionTracker(MotionConfig config);
  // One scan in the world frame (not merged, not cropped) and the sensor position.
  void update(const PointCloud& world_scan, const Vec3& sensor);
  // The tracks currently moving faster than min_speed_mps.
  std::vector<MovingObstacle> movers() const;
  std::size_t tracks() const { return tracks_.size(); }

 private:
  struct Track {
    int id = 0;
    std::deque<std::pair<double, Cluster>> history;  // (stamp, cluster), oldest first
    Vec3 velocity = Vec3::Zero();                    // at the last centroid's stamp
    bool velocity_valid = false;
    double yaw_rate = 0.0;
    bool hidden = false;       // unseen in the latest scan where the lidar could not have seen it
    double last_seen_s = 0.0;  // in its own cluster or merged with others into one (update)
  };
  bool isMover(const Track& track) const;
  // Whether the lidar at `sensor` could have missed the track in a scan of `clusters`.
  bool hiddenFromLidar(const Track& track, double t, const Vec3& sensor,
                       const std::vector<Cluster>& clusters) const;
  void fitVelocity(Track& track) const;
  void fitTurnRate(Track& track) const;
  MotionConfig config_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  double last_scan_s_ = 0.0;
};

}  // namespace mavplan::executive
