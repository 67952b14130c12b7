#pragma once
// What a plugin offers, in one uniform shape for listings (`mavplan plugins`) and docs:
// sampler/map/drone parameters come from their declared ParamSpecs, planner parameters from
// the OMPL ParamSet of a freshly made instance, so neither can drift from the code.
#include <mavplan/plugin_loader.hpp>

#include <string>
#include <vector>

namespace mavplan {

struct ParamDescription {
  std::string name;
  std::string type;           // double, int, bool, string; "ompl" for OMPL ParamSet entries
  std::string default_value;  // for OMPL planners: the value before setup() (0 = computed in setup)
  std::string unit;
  std::string range;  // "[0, 1]", "a, b, c", OMPL's range suggestion, or ""
  std::string description;
};

struct PluginDescription {
  std::string kind;
  std::string type;
  std::string library;
  std::string description;
  std::vector<ParamDescription> params;
};

PluginDescription describePlugin(const PluginEntry& entry);

}  // namespace mavplan
