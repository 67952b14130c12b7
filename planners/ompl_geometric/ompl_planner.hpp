#pragma once
// Internal to the mavplan_ompl_planners plugin: one generic wrapper turns any OMPL geometric
// planner that constructs from a SpaceInformationPtr alone into a PluginClass. The planners
// are split over a few translation units only so their heavy headers compile in parallel.
#include <mavplan/plugin.hpp>

#include <ompl/base/SpaceInformation.h>

#include <memory>
#include <vector>

namespace mavplan::ompl_planners {

// `type` is OMPL's full class name, so configuration files name the planner as OMPL does.
// Parameters are not listed here: the framework reads them from the planner's own ParamSet.
template <class P>
PluginClass omplPlanner(const char* type, const char* description) {
  PluginClass cls;
  cls.kind = PluginKind::Planner;
  cls.type = type;
  cls.description = description;
  cls.make_planner = [](const ompl::base::SpaceInformationPtr& si, const PlanningContext&) {
    return std::static_pointer_cast<ompl::base::Planner>(std::make_shared<P>(si));
  };
  return cls;
}

void addRrtPlanners(std::vector<PluginClass>& classes);      // rrt_planners.cpp
void addTreePlanners(std::vector<PluginClass>& classes);     // tree_planners.cpp
void addRoadmapPlanners(std::vector<PluginClass>& classes);  // roadmap_planners.cpp

}  // namespace mavplan::ompl_planners
