configure_file(include/mavplan/version.hpp.in ${PROJECT_BINARY_DIR}/include/mavplan/version.hpp @ONLY)

# The core: plugin loader, config, registry, collision checking, planning. No PCL here.
add_library(mavplan_framework SHARED
  src/clock.cpp
  src/config.cpp
  src/drone.cpp
  src/bspline.cpp
  src/geometry.cpp
  src/smoothing.cpp
  src/path_metrics.cpp
  src/solve.cpp
  src/path_check.cpp
  src/deadline.cpp
  src/input_file.cpp
  src/elf_check.cpp
  src/shapes.cpp
  src/stats.cpp
  src/ompl_collision.cpp
  src/params.cpp
  src/planning.cpp
  src/plugin_loader.cpp
  src/plugin_description.cpp
  src/plugin_kind.cpp
  src/registry.cpp
  src/sampler_usage.cpp
  src/svg.cpp
  src/voxel_collider.cpp
  src/voxel_feature_transform.cpp
  src/voxel_export.cpp
  src/world.cpp
  src/world_generator.cpp
)
add_library(mavplan::framework ALIAS mavplan_framework)
target_include_directories(mavplan_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  ${OMPL_INCLUDE_DIRS})
find_package(Threads REQUIRED)
target_link_libraries(mavplan_framework
  PUBLIC ${OMPL_LIBRARIES} Eigen3::Eigen yaml-cpp Threads::Threads
  PRIVATE fcl ${OCTOMAP_LIBRARIES} ${CMAKE_DL_LIBS})
target_compile_definitions(mavplan_framework PRIVATE
  MAVPLAN_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# World and problem files (YAML primitives, OctoMap, PCD). Separate so only it links PCL.
add_library(mavplan_world_io SHARED src/world_loader.cpp src/pcd_loader.cpp src/octree_file.cpp src/map_file.cpp)
add_library(mavplan::world_io ALIAS mavplan_world_io)
target_link_libraries(mavplan_world_io PUBLIC mavplan_framework PRIVATE ${OCTOMAP_LIBRARIES} ${PCL_LIBRARIES})
target_include_directories(mavplan_world_io PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(mavplan_world_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# map_file.cpp reads bzip2-compressed scan graphs (liboctomap's example scan.dat.bz2).
find_package(BZip2 REQUIRED)
target_link_libraries(mavplan_world_io PRIVATE BZip2::BZip2)

add_executable(mavplan cli/main.cpp cli/cmd_plugins.cpp cli/cmd_bench.cpp cli/cmd_plan.cpp cli/cmd_planners.cpp cli/cmd_generate.cpp
  cli/json_output.cpp)
target_link_libraries(mavplan PRIVATE mavplan_world_io nlohmann_json::nlohmann_json CLI11::CLI11)
# Installed (and exported as mavplan::framework, mavplan::world_io): see cmake/MavplanInstall.cmake.
mavplan_install_library(mavplan_framework)
mavplan_install_library(mavplan_world_io)
install(TARGETS mavplan RUNTIME DESTINATION ${MAVPLAN_INSTALL_BINDIR})
add_subdirectory(perception)
add_subdirectory(executive)
# `mavplan fly` (the replanning executive, issue 5).
target_sources(mavplan PRIVATE cli/cmd_fly.cpp cli/cmd_settings.cpp)
target_link_libraries(mavplan PRIVATE mavplan_executive)
mavplan_install_library(mavplan_executive)  # the installed CLI needs it (idempotent)
# The bench library (every kind of `mavplan bench`) and the standalone benchmark programs:
# framework/bench/README.md.
add_subdirectory(bench)
target_link_libraries(mavplan PRIVATE mavplan_bench)
