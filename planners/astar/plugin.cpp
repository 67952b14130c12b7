// Plugin manifest: mavplan::AStar.
#include <mavplan/plugin.hpp>

#include "astar.hpp"

MAVPLAN_PLUGIN("lattice A*",
               mavplan::plannerClass<mavplan::AStar>(
                   "mavplan::AStar",
                   "A* over the voxel lattice: 26-connected, no corner cutting, optimal over the lattice"))
