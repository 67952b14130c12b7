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

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginClass cls;
  cls.kind = mavplan::PluginKind::Sampler;
  cls.type = "mavplan::UniformSampler";
  cls.description = "Uniform over the state space bounds (OMPL's default sampler); the baseline";
  cls.make_sampler = [](const mavplan::ParamValues&, const mavplan::PlanningContext&) {
    return mavplan::StateSamplerAllocatorFn([](const ompl::base::StateSpace* space) {
      return std::static_pointer_cast<ompl::base::StateSampler>(
          std::make_shared<mavplan::UniformSampler>(space));
    });
  };
  mavplan::PluginManifest manifest;
  manifest.library = "Uniform state sampler";
  manifest.classes.push_back(std::move(cls));
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)
