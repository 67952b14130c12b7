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
      candidate_state_(
          static_cast<std::uint64_t>(ompl::RNG().uniformInt(0, std::numeric_limits<int>::max())) *
          0x9e3779b97f4a7c15ull),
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

double TrajectoryAwareSampler::uniformSigned() {
  std::uint64_t z = (candidate_state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;  // 53 bits over [-1, 1)
}

Vec3 TrajectoryAwareSampler::randomInBall(const Vec3& center, double radius) {
  // Uniform in the ball by rejection from its cube: 6/π ≈ 1.9 draws of three uniforms on
  // average, a fifth of the cost of a Gaussian direction and a cube-root radius with OMPL's RNG
  // (candidates are most of the refinement's time). Bounded: after 64 misses in a row
  // (p ≈ 1e-20) the centre.
  for (int draw = 0; draw < 64; ++draw) {
    const Vec3 u(uniformSigned(), uniformSigned(), uniformSigned());
    if (u.squaredNorm() <= 1.0) return center + radius * u;
  }
  return center;
}

void TrajectoryAwareSampler::sampleUniform(ompl::base::State* state) {
  inner_->sampleUniform(state);
  if (!obstacles_ || trajectory_.empty()) return;
  const Vec3 sample = toVec3(state);
  // A collision query against a ball of the trigger radius is several times cheaper than a
  // distance query, and far from obstacles (most samples) it settles the question alone.
  if (obstacles_->isFree(sample, RobotBody::sphere(settings_.trigger_distance_m))) return;
  // Any obstacle point within the slack of the nearest places the ball as well (the ball is
  // metres wide); the distance test allows the same slack, so a backend whose ball query is
  // exact (the voxel grid's) refines exactly the samples it did with the nearest point.
  const auto obstacle = obstacles_->roughNearestObstacle(sample, settings_.obstacle_slack_m);
  if (!obstacle || obstacle->distance_m > settings_.trigger_distance_m + settings_.obstacle_slack_m) return;

  const Vec3 center = closestPointOnPath(trajectory_, obstacle->point);
  double radius = settings_.ball_radius_m;
  for (unsigned round = 0; round <= settings_.attempts; ++round, radius *= 2.0) {
    for (unsigned i = 0; i < settings_.points_per_attempt; ++i) {
      const Vec3 c = randomInBall(center, radius);
      if (!bounds_.contains(c)) continue;
      // Farther than fail_safe from *every* obstacle, not only from the one that triggered the
      // refinement (the paper's test): next to a wall or in a voxel map, a point beyond fail_safe
      // of one obstacle point can still touch the next one. Implies the paper's condition. One
      // collision query with a ball of that radius answers it (cheaper than a distance query);
      // it also covers the body when the body is a sphere no larger than the ball.
      if (!obstacles_->isFree(c, RobotBody::sphere(settings_.fail_safe_distance_m))) continue;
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
