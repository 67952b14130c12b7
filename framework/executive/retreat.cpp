// The space-time stage's retreat and the flown trail it goes back along (see space_time.hpp).
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/space_time.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace mavplan::executive {

void recordTrail(std::deque<Vec3>& trail, const Vec3& p) {
  constexpr double kSpacingM = 0.5, kRejoinM = 0.35;
  constexpr std::size_t kMaxPoints = 60;
  if (!p.allFinite()) return;
  // Back near an earlier point: the loop since then is cut, that point stands for p. Looked for
  // at every position, not only every kSpacingM, or a retrace would pass the points it revisits.
  for (std::size_t i = trail.size(); i-- > 0;)
    if (i + 2 < trail.size() && (trail[i] - p).norm() < kRejoinM) {
      trail.erase(trail.begin() + static_cast<std::ptrdiff_t>(i) + 1, trail.end());
      return;
    }
  if (!trail.empty() && (trail.back() - p).norm() < kSpacingM) return;
  trail.push_back(p);
  if (trail.size() > kMaxPoints) trail.pop_front();
}

namespace {
// The vehicle's response lag to a new command (the simulator's first-order lag and the command
// period; safety.hpp's EscapeMotion): it brakes only after it.
constexpr double kResponseLagS = 0.37;
constexpr double kBaseSpacingM = 1.0;  // candidate waiting places along the trail
constexpr double kStandBeyondS = 2.0;  // a waiting place stays clear this long past the horizon
constexpr double kMaxTurnRad = 2.0;    // the profile search cannot stop for sharper turns
constexpr int kRetreatTries = 2;       // candidates timed (a count, not a time: lock-step replays)
// The point at arc length s along `path`, and the index of the segment holding it.
Vec3 pointAlong(const Path3& path, double s, std::size_t* segment) {
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (s <= len || i + 2 == path.size()) {
      *segment = i;
      return path[i] + (path[i + 1] - path[i]) * (len > 0.0 ? std::min(1.0, s / len) : 0.0);
    }
    s -= len;
  }
  *segment = 0;
  return path.front();
}

struct Candidate {
  Path3 way;  // P_current (after the braking stretch) to the waiting place
  bool pocket = false;
  double back_m = 0.0;           // along the trail to its base
  std::size_t base_segment = 0;  // the segment of the trail holding the base
};

// Waiting places along `behind` (cut at max_m) every kBaseSpacingM: side pockets first, nearest
// first (each side), then points of the trail itself, nearest first.
std::vector<Candidate> candidates(const Path3& behind, double max_m, double pocket_m, double known_m) {
  std::vector<Candidate> pockets, trail;
  const double length = std::min(max_m, pathLength(behind));
  for (double back = 0.0; back <= length + 1e-9; back += kBaseSpacingM) {
    std::size_t seg = 0;
    const Vec3 base = pointAlong(behind, back, &seg);
    Path3 way(behind.begin(), behind.begin() + static_cast<std::ptrdiff_t>(seg) + 1);
    if ((way.back() - base).norm() > 1e-6) way.push_back(base);
    if (back > 0.0) trail.push_back({way, false, back, seg});
    const Vec3 along = horizontal(behind[seg + 1] - behind[seg]);
    if (pocket_m <= 0.0 || along.norm() < 1e-6) continue;
    const Vec3 t = along.normalized(), n(-t.y(), t.x(), 0.0);
    for (const double side : {1.0, -1.0}) {
      const Vec3 pocket = base + pocket_m * (side * n + t);
      // Beyond the map's reach around the vehicle "free" only means unseen.
      if ((pocket - behind.front()).norm() > known_m || (base - behind.front()).norm() > known_m) continue;
      Candidate c{way, true, back, seg};
      c.way.push_back(pocket);
      pockets.push_back(std::move(c));
    }
  }
  pockets.insert(pockets.end(), trail.begin(), trail.end());
  return pockets;
}
}  // namespace

bool clearToWait(const Vec3& at, const SpaceTimeInput& in, const MotionConfig& motion,
                 const SpeedProfileLimits& limits) {
  const double reach = in.body.boundingRadius() + limits.margin_m + 0.5 * limits.cell_m;
  const double until_s = motion.prediction_horizon_s + kStandBeyondS;
  for (const MovingObstacle& m : in.movers) {
    if (at.z() < m.z_min - reach || at.z() > m.z_max + reach) continue;  // above or below it
    if (sweepDistance2d(m, in.now_s, 0.0, until_s, at) < m.radius_m + reach) return false;
  }
  return true;
}

ReplanOutcome retreatReplan(const SpaceTimeInput& in, const MotionConfig& motion,
                            const SpeedProfileLimits& limits) {
  ReplanOutcome out;
  const auto started = std::chrono::steady_clock::now();
  auto fail = [&](const std::string& why) {
    out.message = "retreat: " + why;
    out.planner_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return out;
  };
  if (!in.mapped) return fail("no map snapshot");
  if (in.behind.size() < 2 || pathLength(in.behind) < kBaseSpacingM)
    return fail("no flown trail to go back along");
  const Vec3 p = in.behind.front();
  const double body_r = in.body.boundingRadius();
  const RobotBody inflated_body = inflated(in.body, in.safety_margin_m);

  // Moving away from the way back: brake first, along the velocity (a stretch the path starts on,
  // the schedule starting at its end once the vehicle can have stopped there). Moving along it:
  // the schedule starts at once at that speed.
  Path3 braking;
  double delay_s = 0.0, start_speed = 0.0;
  const Vec3 first_back = in.behind[1] - p;
  if (first_back.norm() < 1e-6) return fail("the flown trail starts where the vehicle is");
  const Vec3 back_dir = first_back.normalized();
  const double speed = in.velocity_mps.allFinite() ? in.velocity_mps.norm() : 0.0;
  // The stretch it brakes over is not refused for a mover near it: the vehicle brakes there
  // whatever it is told (a hover brakes the same way); the schedule's own start is checked.
  if (speed > 0.1 && in.velocity_mps.dot(back_dir) < 0.0) {
    const double a = in.brake_mps2 > 0.0 ? in.brake_mps2 : limits.max_accel_mps2;
    const Vec3 stop = p + in.velocity_mps / speed * (speed * kResponseLagS + speed * speed / (2.0 * a));
    delay_s = kResponseLagS + speed / a;
    braking.push_back(stop);
  } else if (speed > 0.1) {
    start_speed = in.velocity_mps.dot(back_dir);
  }

  // The trail's segments free of the map, as freeOfTheMap judges a path starting with the
  // braking stretch: checked once, not per candidate.
  Path3 back_way = braking;
  back_way.insert(back_way.end(), in.behind.begin(), in.behind.end());
  const bool inside_margin = !in.mapped->isFree(back_way.front(), inflated_body);
  auto segmentFree = [&](const Vec3& a, const Vec3& b, bool first) {
    return in.mapped->isSegmentFree(a, b, first && inside_margin ? in.body : inflated_body);
  };
  std::size_t free_segments = 0;  // of back_way
  while (free_segments + 1 < back_way.size() && back_way[free_segments].allFinite() &&
         back_way[free_segments + 1].allFinite() &&
         segmentFree(back_way[free_segments], back_way[free_segments + 1], free_segments == 0))
    ++free_segments;
  const std::size_t offset = braking.size();  // trail segment i is back_way segment i + offset
  // The candidate's way free of the map: the trail up to its base, then the pocket leg.
  auto wayFree = [&](const Candidate& c) {
    if (free_segments < offset) return false;  // the braking stretch itself is blocked
    const std::size_t trail_points = c.way.size() - (c.pocket ? 1 : 0);  // P_current .. base
    if (free_segments < offset + c.base_segment) return false;
    if (free_segments == offset + c.base_segment && trail_points >= 2 &&
        !segmentFree(c.way[trail_points - 2], c.way[trail_points - 1], offset + trail_points == 2))
      return false;  // the stretch to a base inside the first blocked segment
    return !c.pocket || segmentFree(c.way[c.way.size() - 2], c.way.back(), offset + c.way.size() == 2);
  };

  int tried = 0;
  std::string why = "no waiting place clear of the movers and the map within " +
                    std::to_string(motion.space_time_retreat_max_m) + " m";
  for (const Candidate& c :
       candidates(in.behind, motion.space_time_retreat_max_m, motion.space_time_pocket_m, in.known_m)) {
    const Vec3& wait = c.way.back();
    if (!clearToWait(wait, in, motion, limits)) continue;
    Path3 path = braking;
    path.insert(path.end(), c.way.begin(), c.way.end());
    if (firstCusp(path, kMaxTurnRad) < path.size() || !wayFree(c)) continue;
    if (tried++ == kRetreatTries) break;
    auto profile =
        planStopProfile(path, in.movers, in.now_s + delay_s, start_speed, body_r, motion, limits, &why);
    if (!profile) continue;
    if (profile->samples().back().s_m < profile->length() - 1e-6) {
      why = "the vehicle cannot get to a waiting place and stay there";
      continue;
    }
    // Flown: the way there, then back to P_current and on along T_online.
    out.path = path;
    out.path.insert(out.path.end(), c.way.rbegin() + 1, c.way.rend());
    if (in.request.target.size() >= 2)
      out.path.insert(out.path.end(), in.request.target.begin() + 1, in.request.target.end());
    char b[160];
    std::snprintf(b, sizeof b, "T_online timed with a retreat of %.1f m %s: there in %.1f s, waits there",
                  c.back_m, c.pocket ? "to a side pocket" : "along the trail",
                  profile->enterTime(profile->length()) - in.now_s);
    out.solved = true;
    out.retreat = true;
    out.solved_by = b;
    out.margin_m = in.safety_margin_m;
    out.profile = std::make_shared<const SpeedProfile>(std::move(*profile));
    out.planner_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return out;
  }
  return fail(why);
}

}  // namespace mavplan::executive
