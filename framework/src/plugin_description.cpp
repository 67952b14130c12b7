#include <mavplan/plugin_description.hpp>

#include <ompl/base/Planner.h>
#include "probe_space.hpp"

#include <sstream>

namespace mavplan {

namespace {

std::string specRange(const ParamSpec& spec) {
  std::ostringstream out;
  if (!spec.choices.empty()) {
    for (std::size_t i = 0; i < spec.choices.size(); ++i) out << (i ? ", " : "") << spec.choices[i];
  } else if (spec.min || spec.max) {
    out << "[" << (spec.min ? std::to_string(*spec.min) : "-inf") << ", "
        << (spec.max ? std::to_string(*spec.max) : "inf") << "]";
  }
  return out.str();
}

std::vector<ParamDescription> plannerParams(const PluginEntry& entry) {
  // Described on a unit cube: values that OMPL derives from the space in setup() read 0 here.
  auto si = makeProbeSpace();
  auto planner = makePlanner(entry, si, PlanningContext{});
  std::vector<ParamDescription> out;
  for (const auto& [name, param] : planner->params().getParams())
    out.push_back({name, "ompl", param->getValue(), "", param->getRangeSuggestion(), ""});
  return out;
}

}  // namespace

PluginDescription describePlugin(const PluginEntry& entry) {
  PluginDescription d;
  d.kind = toString(entry.cls->kind);
  d.type = entry.cls->type;
  d.library = entry.library->path();
  d.description = entry.cls->description;
  if (entry.cls->kind == PluginKind::Planner) {
    d.params = plannerParams(entry);
  } else {
    for (const auto& spec : entry.cls->params)
      d.params.push_back(
          {spec.name, toString(spec.type), spec.default_value, spec.unit, specRange(spec), spec.description});
  }
  return d;
}

}  // namespace mavplan
