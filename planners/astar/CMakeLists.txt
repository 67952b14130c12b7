mavplan_add_plugin(mavplan_astar SOURCES plugin.cpp astar.cpp)
