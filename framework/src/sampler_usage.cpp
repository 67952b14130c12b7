#include "sampler_usage.hpp"

#include <ompl/base/StateSampler.h>

namespace mavplan {

namespace {

class CountingStateSampler : public ompl::base::StateSampler {
 public:
  CountingStateSampler(const ompl::base::StateSpace* space, ompl::base::StateSamplerPtr inner,
                       std::shared_ptr<std::uint64_t> counter)
      : StateSampler(space), inner_(std::move(inner)), counter_(std::move(counter)) {}

  void sampleUniform(ompl::base::State* state) override {
    ++*counter_;
    inner_->sampleUniform(state);
  }
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override {
    ++*counter_;
    inner_->sampleUniformNear(state, near, distance);
  }
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev) override {
    ++*counter_;
    inner_->sampleGaussian(state, mean, stdDev);
  }

 private:
  ompl::base::StateSamplerPtr inner_;
  std::shared_ptr<std::uint64_t> counter_;
};

}  // namespace

StateSamplerAllocatorFn countingAllocator(StateSamplerAllocatorFn inner,
                                          std::shared_ptr<std::uint64_t> counter) {
  return [inner = std::move(inner), counter = std::move(counter)](const ompl::base::StateSpace* space) {
    return std::make_shared<CountingStateSampler>(space, inner(space), counter);
  };
}

}  // namespace mavplan
