#include "ellipsoid_sampler.hpp"

#include <mavplan/ompl_collision.hpp>
#include <mavplan/plugin.hpp>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Exception.h>

#include <cmath>
#include <optional>

namespace mavplan {

namespace {

Eigen::Matrix3d skew(const Vec3& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Rodrigues for p in the upper hemisphere (p.z >= 0). The paper's factor (1 - p.z)/|v|^2 equals
// 1/(1 + p.z) for a unit p (|v|^2 = 1 - (p.z)^2); that form stays exact as v -> 0 (p = z gives I).
Eigen::Matrix3d rodriguesUpper(const Vec3& p) {
  const Vec3 v = Vec3::UnitZ().cross(p);  // z x p rotates z onto p (the paper's p x z is the inverse)
  const Eigen::Matrix3d k = skew(v);
  return Eigen::Matrix3d::Identity() + k + k * k / (1.0 + p.z());
}

}  // namespace

Eigen::Matrix3d rotationFromZTo(const Vec3& p) {
  if (p.z() >= 0.0) return rodriguesUpper(p);
  // Lower hemisphere: turn z onto -z first (a half turn about x), then rotate -z onto p, which
  // is rotating z onto -p, in the upper hemisphere. Covers the antiparallel case p = -z.
  return rodriguesUpper(-p) * Eigen::Vector3d(1, -1, -1).asDiagonal();
}

EllipsoidSampler::EllipsoidSampler(const ompl::base::StateSpace* space,
                                   std::shared_ptr<const EllipsoidSamplerRegions> regions)
    : ompl::base::StateSampler(space), regions_(std::move(regions)), random_(FastRandom::seededFrom(rng_)) {
  const auto* rv = dynamic_cast<const ompl::base::RealVectorStateSpace*>(space);
  if (!rv || rv->getDimension() != 3)
    throw ompl::Exception("mavplan::EllipsoidSampler needs a 3-D RealVectorStateSpace, got '" +
                          space->getName() + "'");
  const auto& b = rv->getBounds();
  low_ = Vec3(b.low[0], b.low[1], b.low[2]);
  high_ = Vec3(b.high[0], b.high[1], b.high[2]);
}

ompl::base::StateSampler& EllipsoidSampler::defaultSampler() {
  // Made on first use: most samples never need it, and each sampler owns an RNG whose seeding is
  // a measurable share of a fast planner's solve.
  if (!default_) default_ = space_->allocDefaultStateSampler();
  return *default_;
}

Vec3 EllipsoidSampler::drawInside(const SamplingEllipsoid& e) {
  // A point uniform in the unit ball, scaled by the semi-axes, rotated and translated: uniform in
  // the ellipsoid (a linear map keeps uniformity). The paper's Algorithm 1 draws the unit-ball
  // point as a Gaussian direction and a radius U^(1/3); rejection from the cube gives the same
  // distribution at a fifth of the cost (fast_random.hpp).
  return e.center + e.rotation * random_.inUnitBall().cwiseProduct(e.semi_axes);
}

bool EllipsoidSampler::drawInBounds(const SamplingEllipsoid& e, Vec3& out) {
  for (int i = 0; i < regions_->max_bound_rejections; ++i) {
    out = drawInside(e);
    if ((out.array() >= low_.array()).all() && (out.array() <= high_.array()).all()) return true;
  }
  return false;
}

void EllipsoidSampler::sampleUniform(ompl::base::State* state) {
  // Whole-space draws keep every planner probabilistically complete even when no path exists
  // inside the ellipsoid.
  if (random_.uniform01() < regions_->fallback_probability) {
    defaultSampler().sampleUniform(state);
    return;
  }
  const bool sphere =
      regions_->use_vehicle_sphere && random_.uniform01() < regions_->vehicle_sphere_probability;
  Vec3 p;
  if (drawInBounds(sphere ? regions_->vehicle_sphere : regions_->reduced, p))
    fromVec3(p, state);
  else
    defaultSampler().sampleUniform(state);  // the region lies (almost) outside the bounds: never spin
}

void EllipsoidSampler::sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                                         double distance) {
  defaultSampler().sampleUniformNear(state, near, distance);
}

void EllipsoidSampler::sampleGaussian(ompl::base::State* state, const ompl::base::State* mean,
                                      double std_dev) {
  defaultSampler().sampleGaussian(state, mean, std_dev);
}

}  // namespace mavplan

namespace {

using mavplan::ParamSpec;
using mavplan::ParamType;

ParamSpec spec(const char* name, ParamType type, const char* default_value, const char* unit, double min,
               double max, const char* description) {
  ParamSpec s;
  s.name = name;
  s.type = type;
  s.default_value = default_value;
  s.unit = unit;
  s.min = min;
  s.max = max;
  s.description = description;
  return s;
}

std::vector<ParamSpec> params() {
  return {
      spec("conjugate_diameter_m", ParamType::Double, "4.0", "m", 0.01, 1e4,
           "full width of the ellipsoid across the start-goal axis (the paper's d)"),
      spec("transverse_margin_m", ParamType::Double, "1.0", "m", 0.0, 1e4,
           "added to |goal - start| for the full length along the axis (half beyond each end)"),
      spec("fallback_probability", ParamType::Double, "0.05", "", 0.0, 1.0,
           "share of draws from the whole space (keeps planners probabilistically complete)"),
      spec("near_obstacle_distance_m", ParamType::Double, "1.0", "m", 0.0, 1e4,
           "the vehicle sphere is used when the nearest obstacle point is this close to the start"),
      spec("vehicle_sphere_radius_m", ParamType::Double, "2.0", "m", 0.01, 1e4,
           "radius of the ball around the start sampled when it is near an obstacle"),
      spec("vehicle_sphere_probability", ParamType::Double, "0.2", "", 0.0, 1.0,
           "share of the non-fallback draws taken from the vehicle sphere when it is in use"),
      spec("max_bound_rejections", ParamType::Int, "100", "", 1, 1e6,
           "consecutive out-of-bounds draws before one whole-space draw replaces them"),
  };
}

std::shared_ptr<const mavplan::EllipsoidSamplerRegions> makeRegions(const mavplan::ParamValues& params,
                                                                    const mavplan::PlanningContext& context) {
  auto r = std::make_shared<mavplan::EllipsoidSamplerRegions>();
  const mavplan::Vec3 axis = context.goal - context.start;
  const double length = axis.norm();
  const double conjugate_radius = 0.5 * params.getDouble("conjugate_diameter_m");
  r->reduced.center = 0.5 * (context.start + context.goal);
  if (length > 1e-9) {
    // The transverse axis is the local z axis, so the paper's "R aligns z to goal - start" makes
    // it point along goal - start.
    r->reduced.rotation = mavplan::rotationFromZTo(axis / length);
    r->reduced.semi_axes = {conjugate_radius, conjugate_radius,
                            0.5 * (length + params.getDouble("transverse_margin_m"))};
  } else {
    r->reduced.semi_axes = mavplan::Vec3::Constant(conjugate_radius);  // start == goal: no axis, a sphere
  }
  // Computed once per query, not per draw: the start does not move during one planning query.
  const auto nearest = context.obstacles ? context.obstacles->nearestObstacle(context.start) : std::nullopt;
  r->use_vehicle_sphere = nearest && nearest->distance_m <= params.getDouble("near_obstacle_distance_m");
  r->vehicle_sphere.center = context.start;
  r->vehicle_sphere.semi_axes = mavplan::Vec3::Constant(params.getDouble("vehicle_sphere_radius_m"));
  r->vehicle_sphere_probability = params.getDouble("vehicle_sphere_probability");
  r->fallback_probability = params.getDouble("fallback_probability");
  r->max_bound_rejections = static_cast<int>(params.getInt("max_bound_rejections"));
  return r;
}

}  // namespace

MAVPLAN_PLUGIN(
    "Ellipsoid state sampler (improved RRT*)",
    mavplan::samplerClass(
        "mavplan::EllipsoidSampler",
        "Improved RRT* sampling: uniform in the start-goal ellipsoid (+ a ball around a start near "
        "obstacles, + a share of whole-space draws)",
        params(), [](const mavplan::ParamValues& values, const mavplan::PlanningContext& context) {
          return mavplan::StateSamplerAllocatorFn(
              [regions = makeRegions(values, context)](const ompl::base::StateSpace* space) {
                return std::static_pointer_cast<ompl::base::StateSampler>(
                    std::make_shared<mavplan::EllipsoidSampler>(space, regions));
              });
        }))
