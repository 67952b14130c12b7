// The plugin module: offers mavplan::SimDrone (everything else lives in the mavplan_sim library).
#include <mavplan/plugin.hpp>
#include <mavplan/sim/sim_drone.hpp>

namespace {

mavplan::PluginManifest makeManifest() {
  mavplan::PluginClass cls;
  cls.kind = mavplan::PluginKind::Drone;
  cls.type = "mavplan::SimDrone";
  cls.description =
      "built-in simulator: world YAML, VLP-16-style Embree lidar, velocity-tracking quadrotor, ground truth";
  cls.params = mavplan::sim::simDroneParamSpecs();
  cls.make_drone = [](const mavplan::ParamValues& params) -> std::unique_ptr<mavplan::DroneInterface> {
    return std::make_unique<mavplan::sim::SimDrone>(params);
  };
  return {"simulator drone", {cls}};
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)
