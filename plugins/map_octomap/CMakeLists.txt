mavplan_add_plugin(mavplan_map_octomap SOURCES octomap_map.cpp LIBRARIES ${OCTOMAP_LIBRARIES})
target_include_directories(mavplan_map_octomap PRIVATE ${OCTOMAP_INCLUDE_DIRS})
