// Planner registries (registry.hpp): any text is a registry or a mavplan::Error, and every
// planner it accepts can be made for a query.
#include "fuzz_common.hpp"

#include <mavplan/plugin_loader.hpp>

#include <mavplan/config.hpp>
#include <mavplan/ompl_collision.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>

#include <ompl/util/Console.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Holds every plugin library open: a registry's own handles are closed when it goes, and
  // libFuzzer would then read the unmapped library's coverage counters.
  static const mavplan::PluginCatalog keep_plugins_loaded;
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  try {
    const mavplan::PlannerRegistry registry =
        mavplan::PlannerRegistry::fromNode(mavplan::ConfigNode::parse(mavplan::fuzz::text(data, size)));
    static const auto world = std::make_shared<mavplan::FclWorld>();
    const mavplan::Aabb bounds{mavplan::Vec3(0, 0, 0), mavplan::Vec3(4, 4, 4)};
    mavplan::PlanningContext context;
    context.obstacles = world;
    context.bounds = bounds;
    context.start = mavplan::Vec3(1, 1, 1);
    context.goal = mavplan::Vec3(3, 3, 3);
    context.target_trajectory = {context.start, context.goal};
    for (const std::string& id : registry.plannerIds())
      registry.makePlanner(id, mavplan::makeSpaceInformation(bounds, world, context.robot), context);
  } catch (const mavplan::Error&) {
  }
  return 0;
}
