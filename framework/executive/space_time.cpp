// The space-time stage (see space_time.hpp).
#include <mavplan/executive/space_time.hpp>

#include <chrono>
#include <cstdio>

namespace mavplan::executive {

// The plain body on the first stretch only when the vehicle already sits inside the margin (its
// way out), as the estimator's conflict check has it. With the plain body there always, a
// T_online whose first stretch grazed a trunk within the margin was free here and in conflict
// there: each answered the other for 260 s, the vehicle standing still (group seed 8).
bool freeOfTheMap(const Path3& path, const ObstacleQuery& map, const RobotBody& plain,
                  const RobotBody& inflated) {
  if (path.size() < 2) return false;
  const bool inside_margin = !map.isFree(path.front(), inflated);
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    if (!map.isSegmentFree(path[i], path[i + 1], i == 0 && inside_margin ? plain : inflated)) return false;
  return true;
}

SpeedProfileLimits speedProfileLimits(const ControllerConfig& controller, const MotionConfig& motion) {
  SpeedProfileLimits limits;
  limits.max_speed_mps = controller.max_speed_mps;
  // Half the command's acceleration limit: the vehicle's response lags the command, and the
  // schedule is kept by a tracking term on top (executive.cpp: timedSpeed).
  limits.max_accel_mps2 = 0.5 * controller.max_accel_mps2;
  limits.step_s = motion.space_time_step_s;
  limits.margin_m = motion.space_time_margin_m;
  limits.max_time_s = motion.space_time_max_s;
  return limits;
}

ReplanOutcome spaceTimeReplan(const Replanner& replanner, const SpaceTimeInput& in,
                              const MotionConfig& motion, const SpeedProfileLimits& limits,
                              bool plan_spatially) {
  ReplanOutcome out;
  if (!in.mapped) {
    out.message = "space-time: no map snapshot";
    return out;
  }
  const auto started = std::chrono::steady_clock::now();
  Path3 path;
  std::string source = "T_online";
  if (freeOfTheMap(in.request.target, *in.mapped, in.body, inflated(in.body, in.safety_margin_m))) {
    path = in.request.target;
    out.margin_m = in.safety_margin_m;
  } else if (plan_spatially) {
    ReplanOutcome spatial = replanner(in.request, in.mapped);
    out.planner_time_s = spatial.planner_time_s;
    if (!spatial.solved) {
      out.message = "space-time: no path in the map alone (" + spatial.message + ")";
      return out;
    }
    path = std::move(spatial.path);
    out.margin_m = spatial.margin_m;
    source = spatial.solved_by;
  } else {
    out.message = "space-time: T_online is blocked by the map";
    return out;
  }
  // A path that turns back (a retreat being flown: T_online goes to its waiting place and back)
  // is timed to the turn, where the vehicle must be at rest; the rest is flown after it.
  const std::size_t cusp = firstCusp(path);
  const bool turns_back = motion.space_time_retreat && cusp < path.size();
  const Path3 timed_path =
      turns_back ? Path3(path.begin(), path.begin() + static_cast<std::ptrdiff_t>(cusp) + 1) : path;
  std::string why;
  const double body_r = in.body.boundingRadius();
  auto profile =
      turns_back
          ? planStopProfile(timed_path, in.movers, in.now_s, in.speed_mps, body_r, motion, limits, &why)
          : planSpeedProfile(timed_path, in.movers, in.now_s, in.speed_mps, body_r, motion, limits, &why);
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  if (motion.space_time_retreat) {
    // No safe place ahead, or only one that the mover reaches once it comes on past the horizon
    // (the search holds it there; a head-on mover walks into the wait): go back instead, if
    // there is a place to wait that holds.
    const bool stands = profile && profile->samples().back().s_m < profile->length() - 1e-6;
    const bool stands_in_the_way =
        profile && (stands || turns_back) &&
        !clearToWait(profile->pointAt(profile->samples().back().s_m), in, motion, limits);
    if ((!profile && why.rfind("no safe place to stand", 0) == 0) || stands_in_the_way) {
      ReplanOutcome back = retreatReplan(in, motion, limits);
      back.planner_time_s += out.planner_time_s + elapsed();
      if (back.solved || !profile) {
        if (!back.solved) back.message = "space-time: " + why + "; " + back.message;
        return back;
      }
    }
  }
  out.planner_time_s += elapsed();
  if (!profile) {
    out.message = "space-time: " + why;
    return out;
  }
  char b[160];
  std::snprintf(b, sizeof b, "%s timed: %.1f s to %s, waits %.1f s", source.c_str(),
                profile->endTime() - profile->startTime(), profile->reachesEnd() ? "its end" : "a safe stop",
                profile->plannedWaitS());
  out.solved = true;
  out.solved_by = b;
  out.path = path;
  out.retreat = turns_back;  // flown as a retreat: to the turn on its schedule, then on
  out.profile = std::make_shared<const SpeedProfile>(std::move(*profile));
  return out;
}

}  // namespace mavplan::executive
