// An out-of-tree sampler plugin: Gaussian samples around the query's target trajectory.
//
// Each sampleUniform() call picks a point uniformly by arc length along the target trajectory
// (PlanningContext::target_trajectory) and adds isotropic Gaussian noise of `stddev_m`. A share
// `uniform_probability` of the draws is uniform over the bounds instead, so planners stay
// probabilistically complete when the path has to leave the trajectory's neighbourhood.
#include <mavplan/plugin.hpp>

#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace example {

using mavplan::Vec3;

// The target trajectory as a polyline with cumulative arc length. Built once per query and
// shared, read-only, by every sampler the planner allocates.
struct Tube {
  std::vector<Vec3> points;          // at least 2
  std::vector<double> cumulative_m;  // cumulative_m[i]: arc length from points[0] to points[i]
  double stddev_m = 1.0;
  double uniform_probability = 0.1;

  double length_m() const { return cumulative_m.back(); }

  // The point at arc length s (0 <= s <= length_m()).
  Vec3 at(double s) const {
    const auto upper = std::upper_bound(cumulative_m.begin(), cumulative_m.end(), s);
    const std::size_t last_segment = points.size() - 2;
    const std::size_t i = std::min<std::size_t>(
        upper == cumulative_m.begin() ? 0 : static_cast<std::size_t>(upper - cumulative_m.begin()) - 1,
        last_segment);
    const double segment_m = cumulative_m[i + 1] - cumulative_m[i];
    const double t = segment_m > 0.0 ? std::clamp((s - cumulative_m[i]) / segment_m, 0.0, 1.0) : 0.0;
    return points[i] + t * (points[i + 1] - points[i]);
  }
};

std::shared_ptr<const Tube> makeTube(const mavplan::ParamValues& params,
                                     const mavplan::PlanningContext& context) {
  auto tube = std::make_shared<Tube>();
  tube->points = context.target_trajectory;
  if (tube->points.size() < 2) tube->points = {context.start, context.goal};  // e.g. while being described
  tube->cumulative_m.push_back(0.0);
  for (std::size_t i = 1; i < tube->points.size(); ++i)
    tube->cumulative_m.push_back(tube->cumulative_m.back() + (tube->points[i] - tube->points[i - 1]).norm());
  tube->stddev_m = params.getDouble("stddev_m");
  tube->uniform_probability = params.getDouble("uniform_probability");
  return tube;
}

class GaussianSampler : public ompl::base::StateSampler {
 public:
  GaussianSampler(const ompl::base::StateSpace* space, std::shared_ptr<const Tube> tube)
      : ompl::base::StateSampler(space), tube_(std::move(tube)), uniform_(space->allocDefaultStateSampler()) {
    const auto* rv = dynamic_cast<const ompl::base::RealVectorStateSpace*>(space);
    if (!rv || rv->getDimension() != 3)
      throw ompl::Exception("example::GaussianSampler needs a 3-D RealVectorStateSpace, got '" +
                            space->getName() + "'");
    const auto& b = rv->getBounds();
    low_ = Vec3(b.low[0], b.low[1], b.low[2]);
    high_ = Vec3(b.high[0], b.high[1], b.high[2]);
  }

  void sampleUniform(ompl::base::State* state) override {
    if (rng_.uniform01() >= tube_->uniform_probability) {
      // Points outside the bounds are redrawn (clamping would pile samples onto the walls of
      // the box); a tube lying almost entirely outside falls back to a uniform draw.
      for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
        const Vec3 noise(rng_.gaussian01(), rng_.gaussian01(), rng_.gaussian01());
        const Vec3 p = tube_->at(rng_.uniformReal(0.0, tube_->length_m())) + tube_->stddev_m * noise;
        if ((p.array() >= low_.array()).all() && (p.array() <= high_.array()).all()) {
          auto* values = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
          for (int i = 0; i < 3; ++i) values[i] = p[i];
          return;
        }
      }
    }
    uniform_->sampleUniform(state);
  }

  // Local draws around an existing state (EST-style expansion, OMPL's Gaussian valid-state
  // sampler) are about that state's neighbourhood, not the trajectory: OMPL's defaults.
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override {
    uniform_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) override {
    uniform_->sampleGaussian(state, mean, std_dev);
  }

 private:
  static constexpr int kMaxAttempts = 100;
  std::shared_ptr<const Tube> tube_;
  ompl::base::StateSamplerPtr uniform_;
  Vec3 low_, high_;
};

mavplan::ParamSpec param(const char* name, const char* default_value, const char* unit, double min,
                         double max, const char* description) {
  mavplan::ParamSpec spec;
  spec.name = name;
  spec.type = mavplan::ParamType::Double;
  spec.default_value = default_value;
  spec.unit = unit;
  spec.min = min;
  spec.max = max;
  spec.description = description;
  return spec;
}

// The framework validates configured values against the params (type, range) before the
// factory runs; the factory is called once per query, and the allocator it returns for every
// sampler the planner makes.
MAVPLAN_PLUGIN(
    "Example: Gaussian trajectory sampler",
    mavplan::samplerClass(
        "example::GaussianSampler",
        "Gaussian samples around the target trajectory (+ a share of uniform draws)",
        {
            param("stddev_m", "1.0", "m", 0.001, 1e4,
                  "standard deviation of the offset from the trajectory, per axis"),
            param("uniform_probability", "0.1", "", 0.0, 1.0,
                  "share of draws uniform over the bounds (keeps planners probabilistically complete)"),
        },
        [](const mavplan::ParamValues& values, const mavplan::PlanningContext& context) {
          return mavplan::StateSamplerAllocatorFn(
              [tube = makeTube(values, context)](const ompl::base::StateSpace* space)
                  -> ompl::base::StateSamplerPtr { return std::make_shared<GaussianSampler>(space, tube); });
        }))

}  // namespace example
