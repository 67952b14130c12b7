// Plugin manifest: mavplan::TrajectoryAwareRRTstar.
#include <mavplan/plugin.hpp>

#include "trajectory_aware_rrtstar.hpp"

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginClass cls;
  cls.kind = mavplan::PluginKind::Planner;
  cls.type = "mavplan::TrajectoryAwareRRTstar";
  cls.description =
      "The paper's improved RRT*: trajectory-aware sample selection (Algorithm 2), first solution";
  cls.make_planner = [](const ompl::base::SpaceInformationPtr& si, const mavplan::PlanningContext& context) {
    return std::make_shared<mavplan::TrajectoryAwareRRTstar>(si, context);
  };
  return mavplan::PluginManifest{"trajectory-aware RRT*", {cls}};
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)
