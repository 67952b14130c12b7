#pragma once
// The space-time stage beside the planner (motion.space_time): a path that is free of the map,
// timed against the movers' predictions (speed_profile.hpp) so the vehicle slows down, waits
// or passes behind them where no spatial path round their predictions exists.
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/speed_profile.hpp>

#include <deque>
#include <vector>

namespace mavplan::executive {

struct SpaceTimeInput {
  ReplanRequest request;
  ObstacleQueryPtr mapped;  // the map alone, without the movers' predictions
  std::vector<MovingObstacle> movers;
  double now_s = 0.0;      // when the movers were predicted from (the request's time)
  double speed_mps = 0.0;  // the vehicle's speed along request.target at now_s
  RobotBody body;          // the vehicle's own
  double safety_margin_m = 0.0;
  // For the retreat (motion.space_time_retreat): the way back, P_current then the flown trail
  // (recordTrail) newest first; the vehicle's velocity; how far from P_current the map is known
  // (beyond, free means unseen: side pockets stay within it).
  Path3 behind = {};
  Vec3 velocity_mps = Vec3::Zero();
  double brake_mps2 = 0.0;  // the command's acceleration limit (0: the profile's)
  double known_m = 0.0;
};

// request.target (T_online, from request.start) when the map alone leaves it free for the body
// inflated by the safety margin (the first stretch, when the vehicle sits inside the margin,
// for the plain body: its way out); else, with `plan_spatially`, the replanner's path on the
// map alone.
// That path, timed: an outcome with `profile` set, or unsolved with the reason. With
// motion.space_time_retreat: a path that turns back (a retreat being flown) is timed to its turn,
// coming to rest there; and where no safe place to stand exists ahead, or the only one is not
// clearToWait, the retreat (retreatReplan) when there is one.
ReplanOutcome spaceTimeReplan(const Replanner& replanner, const SpaceTimeInput& in,
                              const MotionConfig& motion, const SpeedProfileLimits& limits,
                              bool plan_spatially);

// The retreat, when no safe place to stand exists along the path ahead: the vehicle brakes (a
// stretch ahead along its velocity, where the schedule starts), then goes back along
// in.behind, to a point of it or into a side pocket off it (space_time_pocket_m to one side,
// reached at 45° going back), and stops there: a place clear of every mover's sweep until 2 s
// past the prediction horizon, free of the map for the inflated body, the way there turning by
// at most 115° anywhere. Pockets first (off the mover's line a wait holds; on the trail a
// head-on mover pushes the vehicle back again), nearest first; the first two such candidates
// are timed (planStopProfile) and the first that gets there and can stay is the answer.
// `profile` is the timed way to the waiting place; `path` is that way, then back to P_current
// and on along request.target (a replan from the waiting place goes on once the mover has
// passed: the way back is checked like any T_online after the schedule ends there).
ReplanOutcome retreatReplan(const SpaceTimeInput& in, const MotionConfig& motion,
                            const SpeedProfileLimits& limits);

// `at` is a place to wait at: no mover's predicted sweep comes within its radius + the body +
// limits.margin_m of it from now until 2 s past the prediction horizon (the search holds a
// mover at the horizon; a place only just clear of that is walked into by a head-on mover).
bool clearToWait(const Vec3& at, const SpaceTimeInput& in, const MotionConfig& motion,
                 const SpeedProfileLimits& limits);

// The flown trail the retreat goes back along: positions at least 0.5 m apart, the last 60
// (about 30 m). A position back within 0.35 m of an earlier one (not the last two) cuts the
// trail there, so the trail is a way back without the loops the vehicle flew, and a retreat
// along it eats it.
void recordTrail(std::deque<Vec3>& trail, const Vec3& p);

// `path` is free of `map` for the inflated body, its first stretch for the plain one when the
// vehicle at its start already sits inside the margin (its way out, as the conflict check has it).
bool freeOfTheMap(const Path3& path, const ObstacleQuery& map, const RobotBody& plain,
                  const RobotBody& inflated);

// The limits a mission's controller and motion settings give the profile search.
SpeedProfileLimits speedProfileLimits(const ControllerConfig& controller, const MotionConfig& motion);

}  // namespace mavplan::executive
