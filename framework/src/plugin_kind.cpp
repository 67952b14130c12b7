#include <mavplan/plugin.hpp>

namespace mavplan {

const char* toString(PluginKind kind) {
  switch (kind) {
    case PluginKind::Planner: return "planner";
    case PluginKind::Sampler: return "sampler";
    case PluginKind::Map: return "map";
    case PluginKind::Drone: return "drone";
  }
  return "?";
}

}  // namespace mavplan
