#include "trajectory_aware_sampler.hpp"

#include <mavplan/geometry.hpp>
#include <mavplan/ompl_collision.hpp>

#include <ompl/util/RandomNumbers.h>

#include <cmath>
#include <limits>

namespace mavplan {

TrajectoryAwareSampler::TrajectoryAwareSampler(const ompl::base::StateSpace* space,
                                               ompl::base::StateSamplerPtr inner, ObstacleQueryPtr obstacles,
                                               RobotBody body, Path3 trajectory, Aabb bounds,
                                               TrajectoryAwareSettings settings,
                                               std::shared_ptr<std::atomic<std::uint64_t>> refined_counter)
    : StateSampler(space),
      inner_(std::move(inner)),
      obstacles_(std::move(obstacles)),
      body_(body),
      trajectory_(std::move(trajectory)),
      bounds_(bounds),
      settings_(settings),
      candidates_(FastRandom::seededFrom(rng_)),
      refined_(refined_counter ? std::move(refined_counter)
                               : std::make_shared<std::atomic<std::uint64_t>>(0)) {}

void declareTrajectoryAwareParams(ompl::base::ParamSet& params, TrajectoryAwareSettings& s) {
  // Units in the names: these are ours, not OMPL's.
  auto real = [&params](const std::string& name, double& value, const std::string& range) {
    params.declareParam<double>(
        name, [&value](double v) { value = v; }, [&value] { return value; });
    params[name].setRangeSuggestion(range);
  };
  auto count = [&params](const std::string& name, unsigned& value, const std::string& range) {
    params.declareParam<unsigned>(
        name, [&value](unsigned v) { value = v; }, [&value] { return value; });
    params[name].setRangeSuggestion(range);
  };
  real("trigger_distance_m", s.trigger_distance_m, "0.:0.1:100.");
  real("ball_radius_m", s.ball_radius_m, "0.01:0.1:100.");
  count("points_per_attempt", s.points_per_attempt, "1:1:1000");
  count("attempts", s.attempts, "0:1:10");
  real("fail_safe_distance_m", s.fail_safe_distance_m, "0.:0.1:100.");
  real("obstacle_slack_m", s.obstacle_slack_m, "0.:0.1:10.");
}

void prepareTrajectoryAwareQueries(const ObstacleQuery& obstacles, const TrajectoryAwareSettings& settings,
                                   const Vec3& near) {
  obstacles.prepare(RobotBody::sphere(settings.trigger_distance_m));
  obstacles.prepare(RobotBody::sphere(settings.fail_safe_distance_m));
  obstacles.roughNearestObstacle(near, settings.obstacle_slack_m);  // the first call builds a field
}

void TrajectoryAwareSampler::sampleUniform(ompl::base::State* state) {
  inner_->sampleUniform(state);
  if (!obstacles_ || trajectory_.empty()) return;
  const Vec3 sample = toVec3(state);
  // Whether a ball of the trigger radius meets an obstacle is several times cheaper to ask than
  // a distance, and far from obstacles (most samples) it settles the question alone. Asked
  // within the slack: at obstacle borders an occupancy grid answers from one bit instead of an
  // exact search (then a sample up to the slack beyond the trigger distance may be refined too,
  // as the distance test below allows).
  if (!obstacles_->obstacleNear(sample, settings_.trigger_distance_m, settings_.obstacle_slack_m)) return;
  // Any obstacle point within the slack of the nearest places the ball as well (the ball is
  // metres wide); the distance test allows the same slack, so a backend that judges the ball
  // exactly refines exactly the samples it would with the nearest point.
  const auto obstacle = obstacles_->roughNearestObstacle(sample, settings_.obstacle_slack_m);
  if (!obstacle || obstacle->distance_m > settings_.trigger_distance_m + settings_.obstacle_slack_m) return;

  const Vec3 center = closestPointOnPath(trajectory_, obstacle->point);
  double radius = settings_.ball_radius_m;
  for (unsigned round = 0; round <= settings_.attempts; ++round, radius *= 2.0) {
    for (unsigned i = 0; i < settings_.points_per_attempt; ++i) {
      const Vec3 c = center + radius * candidates_.inUnitBall();
      if (!bounds_.contains(c)) continue;
      // Farther than fail_safe from *every* obstacle, not only from the one that triggered the
      // refinement (the paper's test): next to a wall or in a voxel map, a point beyond fail_safe
      // of one obstacle point can still touch the next one. Implies the paper's condition. One
      // collision query with a ball of that radius answers it (cheaper than a distance query);
      // it also covers the body when the body is a sphere no larger than the ball. Asked within
      // the slack, so it may reject a candidate up to the slack beyond fail_safe, never pass one
      // closer than fail_safe.
      if (obstacles_->obstacleNear(c, settings_.fail_safe_distance_m, settings_.obstacle_slack_m)) continue;
      if (!(body_.shape == RobotBody::Shape::Sphere && body_.radius_m <= settings_.fail_safe_distance_m) &&
          !obstacles_->isFree(c, body_))
        continue;
      fromVec3(c, state);
      refined_->fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  // No candidate: keep the original sample, so the planner stays probabilistically complete.
}

}  // namespace mavplan
