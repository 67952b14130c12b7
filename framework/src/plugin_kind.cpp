#include <mavplan/plugin.hpp>

namespace mavplan {

const char* toString(PluginKind kind) {
  switch (kind) {
    case PluginKind::Planner:
      return "planner";
    case PluginKind::Sampler:
      return "sampler";
    case PluginKind::Map:
      return "map";
    case PluginKind::Drone:
      return "drone";
  }
  return "?";
}

}  // namespace mavplan

#include <mavplan/planner_report.hpp>

namespace mavplan {

// Key function: anchors PlannerReport's type information in the framework library, so a
// dynamic_cast across the plugin boundary finds one shared type.
PlannerReport::~PlannerReport() = default;

}  // namespace mavplan
