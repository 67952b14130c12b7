#pragma once
// The baseline sampler: uniform over the state space's bounds. Other samplers are compared
// against it, and it shows that a planner + sampler pairing from the registry works.
#include <ompl/base/StateSampler.h>

namespace mavplan {

// Delegates every draw to the space's *default* sampler. allocDefaultStateSampler (not
// allocStateSampler) matters: the registry installs this class as the space's sampler
// allocator, so allocStateSampler would hand back another UniformSampler, recursively.
class UniformSampler : public ompl::base::StateSampler {
 public:
  explicit UniformSampler(const ompl::base::StateSpace* space);

  void sampleUniform(ompl::base::State* state) override;
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) override;

 private:
  ompl::base::StateSamplerPtr default_;
};

}  // namespace mavplan
