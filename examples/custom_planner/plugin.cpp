// The plugin's manifest: what the library offers, declared in the binary itself.
#include <mavplan/plugin.hpp>

#include "greedy_rrt.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginClass cls;
  cls.kind = mavplan::PluginKind::Planner;
  cls.type = "example::GreedyRRT";
  cls.description = "RRT that tries a straight connection to the goal from every new vertex (first solution)";
  // No cls.params for planners: the framework reads the OMPL parameters the planner declares
  // (declareParam in its constructor) from an instance.
  cls.make_planner = [](const ompl::base::SpaceInformationPtr& si, const mavplan::PlanningContext&) {
    return std::make_shared<example::GreedyRRT>(si);
  };
  return mavplan::PluginManifest{"Example: greedy RRT planner", {cls}};
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)
