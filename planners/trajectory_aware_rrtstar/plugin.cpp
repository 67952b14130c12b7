// Plugin manifest: mavplan::TrajectoryAwareRRTstar and mavplan::TrajectoryAwareRRTConnect.
#include <mavplan/plugin.hpp>

#include "trajectory_aware_rrtconnect.hpp"
#include "trajectory_aware_rrtstar.hpp"

MAVPLAN_PLUGIN(
    "trajectory-aware RRT*",
    mavplan::plannerClass<mavplan::TrajectoryAwareRRTstar>(
        "mavplan::TrajectoryAwareRRTstar",
        "The paper's improved RRT*: trajectory-aware sample selection (Algorithm 2), first solution"),
    mavplan::plannerClass<mavplan::TrajectoryAwareRRTConnect>(
        "mavplan::TrajectoryAwareRRTConnect",
        "The improved planner, bidirectional: RRT-Connect on trajectory-aware samples (Algorithm 2)"))
