// Plugin manifest: mavplan::TrajectoryAwareRRTstar.
#include <mavplan/plugin.hpp>

#include "trajectory_aware_rrtstar.hpp"

MAVPLAN_PLUGIN(
    "trajectory-aware RRT*",
    mavplan::plannerClass<mavplan::TrajectoryAwareRRTstar>(
        "mavplan::TrajectoryAwareRRTstar",
        "The paper's improved RRT*: trajectory-aware sample selection (Algorithm 2), first solution"))
