#include "uniform_sampler.hpp"

#include <mavplan/plugin.hpp>

#include <ompl/base/StateSpace.h>

namespace mavplan {

UniformSampler::UniformSampler(const ompl::base::StateSpace* space)
    : ompl::base::StateSampler(space), default_(space->allocDefaultStateSampler()) {}

void UniformSampler::sampleUniform(ompl::base::State* state) { default_->sampleUniform(state); }

void UniformSampler::sampleUniformNear(ompl::base::State* state, const ompl::base::State* near,
                                       double distance) {
  default_->sampleUniformNear(state, near, distance);
}

void UniformSampler::sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) {
  default_->sampleGaussian(state, mean, std_dev);
}

}  // namespace mavplan

MAVPLAN_PLUGIN("Uniform state sampler",
               mavplan::samplerClass<mavplan::UniformSampler>(
                   "mavplan::UniformSampler",
                   "Uniform over the state space bounds (OMPL's default sampler); the baseline"))
