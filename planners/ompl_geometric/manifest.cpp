// The manifest of the stock OMPL geometric planners plugin.
#include "ompl_planner.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "OMPL geometric planners";
  mavplan::ompl_planners::addRrtPlanners(manifest.classes);
  mavplan::ompl_planners::addTreePlanners(manifest.classes);
  mavplan::ompl_planners::addRoadmapPlanners(manifest.classes);
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)
