// The plugin's manifest: what the library offers, declared in the binary itself. No params for
// planners: the framework reads the OMPL parameters the planner declares (declareParam in its
// constructor) from an instance.
#include <mavplan/plugin.hpp>

#include "greedy_rrt.hpp"

MAVPLAN_PLUGIN("Example: greedy RRT planner",
               mavplan::plannerClass<example::GreedyRRT>(
                   "example::GreedyRRT",
                   "RRT that tries a straight connection to the goal from every new vertex (first solution)"))
