# The simulator: a static library (tests and framework/bench/tools/sim_bench.cpp link it) and the plugin module.
find_package(embree 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(mavplan_sim STATIC
  src/world.cpp
  src/encounters.cpp
  src/lidar.cpp
  src/vehicle.cpp
  src/ground_truth.cpp
  src/params.cpp
  src/faults.cpp
  src/sim_drone.cpp)
target_include_directories(mavplan_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(mavplan_sim SYSTEM PRIVATE ${EMBREE_INCLUDE_DIRS})
target_link_libraries(mavplan_sim PUBLIC mavplan::framework PRIVATE ${EMBREE_LIBRARY} Threads::Threads)
# Hidden like a plugin's own code, since the plugin module links it in.
set_target_properties(mavplan_sim PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

mavplan_add_plugin(mavplan_drone_sim SOURCES src/plugin.cpp LIBRARIES mavplan_sim)
# Never unloaded: Embree starts TBB worker threads that outlive every Embree device, and
# dlclose of the plugin would unmap libembree/libtbb under them (a crash seen at process exit
# after a mission). Keeping this one library resident is the standard cure.
target_link_options(mavplan_drone_sim PRIVATE -Wl,-z,nodelete)

