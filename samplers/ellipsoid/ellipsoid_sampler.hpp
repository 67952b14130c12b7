#pragma once
// The improved RRT*'s sampler (the paper's X_reduced): uniform inside a prolate ellipsoid whose
// transverse axis runs from the query's start to its goal, plus a ball around the vehicle when
// the start is close to an obstacle and a small share of whole-space draws.
#include <ompl/base/StateSampler.h>

#include <mavplan/fast_random.hpp>
#include <mavplan/geometry.hpp>
#include <memory>

namespace mavplan {

// A solid ellipsoid: centre + R diag(semi_axes) applied to the unit ball.
struct SamplingEllipsoid {
  Vec3 center = Vec3::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // columns: the local axes in the world
  Vec3 semi_axes = Vec3::Ones();                           // along the local x, y, z axes (m)
};

// Everything a sampler draws from, fixed for one query (shared by every sampler the planner
// allocates).
struct EllipsoidSamplerRegions {
  SamplingEllipsoid reduced;         // X_reduced
  bool use_vehicle_sphere = false;   // the start was within near_obstacle_distance_m of an obstacle
  SamplingEllipsoid vehicle_sphere;  // ball around the start
  double vehicle_sphere_probability = 0.0;
  double fallback_probability = 0.0;
  int max_bound_rejections = 1;
};

// The rotation taking the local z axis onto the unit vector `p`.
Eigen::Matrix3d rotationFromZTo(const Vec3& p);

class EllipsoidSampler : public ompl::base::StateSampler {
 public:
  // `space` must be a 3-D RealVectorStateSpace (throws ompl::Exception otherwise).
  EllipsoidSampler(const ompl::base::StateSpace* space,
                   std::shared_ptr<const EllipsoidSamplerRegions> regions);

  void sampleUniform(ompl::base::State* state) override;
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) override;

 private:
  // Algorithm 1 for one point: uniform in the unit ball, scaled, rotated, translated.
  Vec3 drawInside(const SamplingEllipsoid& e);
  // Redraws until inside the space's bounds; false after max_bound_rejections misses.
  bool drawInBounds(const SamplingEllipsoid& e, Vec3& out);

  // The space's default sampler, for the fallback draws and the local ones (made on first use).
  ompl::base::StateSampler& defaultSampler();

  std::shared_ptr<const EllipsoidSamplerRegions> regions_;
  ompl::base::StateSamplerPtr default_;
  Vec3 low_, high_;
  FastRandom random_;  // every draw of this sampler, seeded from rng_ (OMPL's seed fixes it)
};

}  // namespace mavplan
