// Plugin manifest: mavplan::AStar.
#include <mavplan/plugin.hpp>

#include "astar.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginClass cls;
  cls.kind = mavplan::PluginKind::Planner;
  cls.type = "mavplan::AStar";
  cls.description = "A* over the voxel lattice: 26-connected, no corner cutting, optimal over the lattice";
  cls.make_planner = [](const ompl::base::SpaceInformationPtr& si, const mavplan::PlanningContext& context) {
    return std::make_shared<mavplan::AStar>(si, context);
  };
  return mavplan::PluginManifest{"lattice A*", {cls}};
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)
