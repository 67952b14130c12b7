#pragma once
// The space-time stage beside the planner (motion.space_time): a path that is free of the map,
// timed against the movers' predictions (speed_profile.hpp) so the vehicle slows down, waits
// or passes behind them where no spatial path round their predictions exists.
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/speed_profile.hpp>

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
};

// request.target (T_online, from request.start) when the map alone leaves it free for the body
// inflated by the safety margin (the first stretch, when the vehicle sits inside the margin,
// for the plain body: its way out); else, with `plan_spatially`, the replanner's path on the
// map alone.
// That path, timed: an outcome with `profile` set, or unsolved with the reason.
ReplanOutcome spaceTimeReplan(const Replanner& replanner, const SpaceTimeInput& in,
                              const MotionConfig& motion, const SpeedProfileLimits& limits,
                              bool plan_spatially);

// The limits a mission's controller and motion settings give the profile search.
SpeedProfileLimits speedProfileLimits(const ControllerConfig& controller, const MotionConfig& motion);

}  // namespace mavplan::executive
