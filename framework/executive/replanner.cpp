#include <mavplan/deadline.hpp>
#include <mavplan/executive/replanner.hpp>
#include <mavplan/ompl_collision.hpp>
#include <mavplan/path_check.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/solve.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

namespace mavplan::executive {

bool PlannerQuarantine::contains(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ids_.count(id) > 0;
}

void PlannerQuarantine::add(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  ids_.insert(id);
}

namespace {
// One planner run start -> goal with `body`; the rest of the request (bounds, target) as given.
// Runs on a thread of its own (callWithDeadline): takes everything by value.
ReplanOutcome planOnce(std::shared_ptr<const PlannerRegistry> registry, std::string id, double time_limit_s,
                       double iterations_per_s, ReplanRequest request, Vec3 start_p, Vec3 goal_p, Aabb bounds,
                       RobotBody body, ObstacleQueryPtr snapshot) {
  const PlannerInstance& instance = registry->planner(id);
  PlanningContext context;
  context.obstacles = snapshot;
  context.robot = body;
  context.bounds = bounds;
  context.start = start_p;
  context.goal = goal_p;
  context.target_trajectory = request.target.size() >= 2 ? request.target : Path3{start_p, goal_p};
  ConfiguredPlanner configured =
      registry->makePlanner(id, makeSpaceInformation(bounds, snapshot, body), context);

  SolveRequest solve_request;
  solve_request.termination = instance.termination;
  solve_request.time_limit_s = time_limit_s;
  if (iterations_per_s > 0.0)
    solve_request.max_iterations =
        std::max<long>(1, static_cast<long>(std::ceil(time_limit_s * iterations_per_s)));
  solve_request.smooth_approximate = false;                              // never flown: no time spent on it
  const SolveResult solved = solve(configured, context, solve_request);  // checks the raw path
  ReplanOutcome out;
  out.planner_time_s = solved.time_s;
  if (!solved.exact || solved.path.empty()) {
    out.message =
        "planner " + id + ": " + solved.status + (solved.message.empty() ? "" : " (" + solved.message + ")");
    return out;
  }
  // Smoothing is ours, but nothing reaches the vehicle unchecked: a defective smoothed path
  // gives way to the raw one.
  PathCheck check;
  check.map = snapshot.get();
  check.body = body;
  check.start = start_p;
  check.goal = goal_p;
  check.tolerance_m = 1e-3;
  out.path = solved.smoothed && pathDefect(solved.smoothed->path, check).empty() ? solved.smoothed->path
                                                                                 : solved.path;
  out.solved = out.path.size() >= 2;
  if (out.solved) out.solved_by = id;
  return out;
}

// planOnce within its hard deadline; a late planner is quarantined and fails.
ReplanOutcome planGuarded(const std::shared_ptr<const PlannerRegistry>& registry, const std::string& id,
                          double time_limit_s, double iterations_per_s, const ReplanRequest& request,
                          const Vec3& start_p, const Vec3& goal_p, const Aabb& bounds, const RobotBody& body,
                          const ObstacleQueryPtr& snapshot, PlannerQuarantine* quarantine) {
  ReplanOutcome out;
  if (quarantine && quarantine->contains(id)) {
    out.message = "planner " + id + " skipped: it missed its hard deadline earlier";
    return out;
  }
  const double deadline_s = plannerHardDeadlineS(time_limit_s);
  const auto started = std::chrono::steady_clock::now();
  std::optional<ReplanOutcome> done;
  try {
    done = callWithDeadline<ReplanOutcome>(
        [=] {
          return planOnce(registry, id, time_limit_s, iterations_per_s, request, start_p, goal_p, bounds,
                          body, snapshot);
        },
        deadline_s);
  } catch (const std::exception& e) {
    out.message = "planner " + id + " threw: " + e.what();
    return out;
  }
  if (done) return *done;
  if (quarantine) quarantine->add(id);
  out.planner_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  char b[160];
  std::snprintf(b, sizeof b,
                "planner %s did not return within its hard deadline (%.2f s for a %.3f s limit): "
                "abandoned, not asked again",
                id.c_str(), deadline_s, time_limit_s);
  out.message = b;
  return out;
}

// The closest point within max_m of p that is free for `inflated`, reachable from p in a
// straight line free for `plain` (the vehicle's true body), inside `bounds`.
std::optional<Vec3> nearestFreeStart(const ObstacleQuery& map, const Vec3& p, const RobotBody& inflated,
                                     const RobotBody& plain, const Aabb& bounds, double max_m) {
  for (double r = 0.1; r <= max_m + 1e-9; r += 0.1)
    for (int e = -1; e <= 1; ++e)
      for (int k = 0; k < 16; ++k) {
        const double az = k * M_PI / 8.0, el = e * M_PI / 6.0;
        const Vec3 q = p + r * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        if ((q.array() < bounds.min.array()).any() || (q.array() > bounds.max.array()).any()) continue;
        if (map.isFree(q, inflated) && map.isSegmentFree(p, q, plain)) return q;
      }
  return std::nullopt;
}
}  // namespace

ReplanOutcome replanOnSnapshot(std::shared_ptr<const PlannerRegistry> registry,
                               const ReplannerConfig& configured, const ReplanRequest& request,
                               const ObstacleQueryPtr& snapshot, PlannerQuarantine* quarantine) {
  ReplannerConfig config = configured;
  if (request.time_limit_s > 0.0) config.time_limit_s = std::min(config.time_limit_s, request.time_limit_s);
  ReplanOutcome out;
  if (!snapshot) {
    out.message = "no map snapshot";
    return out;
  }
  const std::string id = config.planner_id.empty() ? registry->defaultPlannerId() : config.planner_id;

  // The planning volume: everything the request spans, plus a margin, above the floor.
  Aabb bounds{request.start, request.start};
  auto grow = [&](const Vec3& p) {
    bounds.min = bounds.min.cwiseMin(p);
    bounds.max = bounds.max.cwiseMax(p);
  };
  grow(request.goal);
  for (const Vec3& p : request.target) grow(p);
  const Vec3 margin(config.bounds_margin_m, config.bounds_margin_m, 0.0);
  bounds.min -= margin;
  bounds.max += margin;
  // Vertically the volume follows the goal (on T_target) and the start, not T_online's points:
  // after a replan T_online is T_projected, and a margin around *its* points let each replan
  // climb another vertical_margin_m, ratcheting up over trunk tops the ±15° lidar never saw
  // (a contact at 3.8 m on a 2 m mission, soak of 2026-12-18). The start is always inside; a
  // climbing T_target rises from start to goal, so its points are too.
  bounds.min.z() = std::min(request.start.z(), request.goal.z() - config.vertical_margin_m);
  bounds.max.z() = std::max(request.start.z(), request.goal.z() + config.vertical_margin_m);
  bounds.min.z() = std::max(bounds.min.z(),
                            std::min(config.min_altitude_m, std::min(request.start.z(), request.goal.z())));
  bounds.max.z() = std::min(bounds.max.z(),
                            std::max(config.max_altitude_m, std::max(request.start.z(), request.goal.z())));

  const RobotBody inflated_body = inflated(config.body, config.safety_margin_m);
  RobotBody body = inflated_body;
  // A start inside the margin (the vehicle drifted, or a mover's prediction reaches it): plan
  // from the nearest point clear of the margin, reached by a short straight hop. Planning the
  // whole path with the plain body instead leaves the sampler squeezed through the margin and
  // is what made replans time out again and again (docs/fly/README.md).
  Vec3 start = request.start;
  std::optional<Vec3> hop_from;
  if (!snapshot->isFree(start, body) && config.start_escape_m > 0.0)
    if (auto q = nearestFreeStart(*snapshot, start, body, config.body, bounds, config.start_escape_m)) {
      hop_from = start;
      start = *q;
    }
  // Start or goal inside the margin: the widest of half the margin and the plain body that
  // fits both (a path planned with the plain body may graze trunks all the way; half the margin
  // keeps room for tracking errors wherever it can).
  if (!snapshot->isFree(start, body) || !snapshot->isFree(request.goal, body)) {
    const RobotBody half_body = inflated(config.body, 0.5 * config.safety_margin_m);
    body = snapshot->isFree(start, half_body) && snapshot->isFree(request.goal, half_body) ? half_body
                                                                                           : config.body;
  }
  if (!snapshot->isFree(start, body)) {
    out.message = "start is occupied in the map";
    return out;
  }
  if (!snapshot->isFree(request.goal, body)) {
    out.message = "goal is occupied in the map";
    return out;
  }
  const bool has_fallback = !config.fallback_planner_id.empty() && config.fallback_planner_id != id;
  const double primary_s = has_fallback && config.primary_time_limit_s > 0.0
                               ? std::min(config.primary_time_limit_s, config.time_limit_s)
                               : config.time_limit_s;
  out = planGuarded(registry, id, primary_s, config.iterations_per_s, request, start, request.goal, bounds,
                    body, snapshot, quarantine);
  if (!out.solved && has_fallback) {
    // A different planner (by default bidirectional RRT-Connect) for the cases the primary
    // one cannot solve within its share; its time adds to the planner time.
    const double first_s = out.planner_time_s;
    const std::string first_message = out.message;
    // At least its own share: a primary abandoned at its hard deadline has used more than its
    // limit, and must not leave the fallback nothing.
    const double fallback_s =
        config.primary_time_limit_s > 0.0
            ? std::max({config.time_limit_s - first_s, config.time_limit_s - primary_s, 0.001})
            : config.time_limit_s;
    out = planGuarded(registry, config.fallback_planner_id, fallback_s, config.iterations_per_s, request,
                      start, request.goal, bounds, body, snapshot, quarantine);
    out.planner_time_s += first_s;
    if (!out.solved) out.message = first_message + "; fallback " + out.message;
  }
  if (out.solved && hop_from) out.path.insert(out.path.begin(), *hop_from);
  out.margin_m = body.radius_m - config.body.radius_m;
  return out;
}

Replanner makeRegistryReplanner(std::shared_ptr<const PlannerRegistry> registry, ReplannerConfig config) {
  auto quarantine = std::make_shared<PlannerQuarantine>();
  return [registry = std::move(registry), config = std::move(config), quarantine](
             const ReplanRequest& request, const ObstacleQueryPtr& snapshot) {
    return replanOnSnapshot(registry, config, request, snapshot, quarantine.get());
  };
}

}  // namespace mavplan::executive
