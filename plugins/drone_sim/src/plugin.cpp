// The plugin module: offers mavplan::SimDrone (everything else lives in the mavplan_sim library).
#include <mavplan/plugin.hpp>
#include <mavplan/sim/sim_drone.hpp>

MAVPLAN_PLUGIN("simulator drone", mavplan::droneClass<mavplan::sim::SimDrone>(
                                      "mavplan::SimDrone",
                                      "built-in simulator: world YAML, VLP-16-style Embree lidar, "
                                      "velocity-tracking quadrotor, ground truth",
                                      mavplan::sim::simDroneParamSpecs()))
