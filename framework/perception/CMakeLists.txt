# The lidar cloud pipeline. Separate from the core so that only it (and mavplan_world_io)
# links PCL; its public headers (include/mavplan/perception/) are PCL-free.
add_library(mavplan_perception SHARED
  cloud_pipeline.cpp
  pcl_stages.cpp
  pipeline_config.cpp
  range_image_ground.cpp
  sphere_voxels.cpp
)
add_library(mavplan::perception ALIAS mavplan_perception)
target_link_libraries(mavplan_perception PUBLIC mavplan_framework PRIVATE ${PCL_LIBRARIES})
target_include_directories(mavplan_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
if(COMMAND mavplan_install_library)
  mavplan_install_library(mavplan_perception)
endif()
