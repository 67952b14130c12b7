#pragma once
// A sampler class for the duplicate-type test plugins: the space's default sampler.
#include <ompl/base/StateSpace.h>

#include <mavplan/plugin.hpp>
#include <string>

namespace mavplan_test {

inline mavplan::PluginClass dupSampler(const std::string& type, const std::string& description) {
  mavplan::PluginClass cls;
  cls.kind = mavplan::PluginKind::Sampler;
  cls.type = type;
  cls.description = description;
  cls.make_sampler = [](const mavplan::ParamValues&, const mavplan::PlanningContext&) {
    return mavplan::StateSamplerAllocatorFn(
        [](const ompl::base::StateSpace* space) { return space->allocDefaultStateSampler(); });
  };
  return cls;
}

}  // namespace mavplan_test
