include(GoogleTest)

# Test data written at build time lives here (never in the source tree).
set(MAVPLAN_TEST_DATA_DIR ${PROJECT_BINARY_DIR}/test_data)
file(MAKE_DIRECTORY ${MAVPLAN_TEST_DATA_DIR})

# Per-test limit. Sanitized Debug builds run the heaviest tests 5-20x slower (the 2-million-point
# cloud, random-world A*, path smoothing: 200-300 s under ASan on 2 shared cores).
if(MAVPLAN_SANITIZE STREQUAL "")
  set(MAVPLAN_TEST_TIMEOUT_S 300)
else()
  set(MAVPLAN_TEST_TIMEOUT_S 1200)
endif()

function(mavplan_test name)
  add_executable(${name} ${ARGN})
  # OctoMap: tests build trees and read .bt files directly (analytic_world.hpp).
  target_link_libraries(${name} PRIVATE mavplan_world_io GTest::gtest GTest::gtest_main ${OCTOMAP_LIBRARIES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${OCTOMAP_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE
    MAVPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MAVPLAN_TEST_DATA_DIR="${MAVPLAN_TEST_DATA_DIR}"
    MAVPLAN_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins"
    MAVPLAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # PRE_TEST: discover when ctest runs, so sanitizer options set for ctest apply to discovery too.
  # MAVPLAN_TEST_LOCK (set by the caller): tests that must not run beside each other.
  set(lock "")
  if(MAVPLAN_TEST_LOCK)
    set(lock RESOURCE_LOCK ${MAVPLAN_TEST_LOCK})
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${MAVPLAN_TEST_TIMEOUT_S} ${lock})
endfunction()

add_subdirectory(plugins)

mavplan_test(test_params test_params.cpp)
add_dependencies(test_params mavplan_test_plugins)
mavplan_test(test_config test_config.cpp)
mavplan_test(test_plugin_loader test_plugin_loader.cpp)
target_link_libraries(test_plugin_loader PRIVATE ${CMAKE_DL_LIBS})  # dlopen(RTLD_NOLOAD) checks
add_dependencies(test_plugin_loader mavplan_test_plugins)
mavplan_test(test_world test_world.cpp)
mavplan_test(test_world_loader test_world_loader.cpp)
mavplan_test(test_damaged_maps test_damaged_maps.cpp)
mavplan_test(test_registry test_registry.cpp)
mavplan_test(test_planning test_planning.cpp)
mavplan_test(test_solve test_solve.cpp)
add_dependencies(test_solve mavplan_ompl_planners mavplan_trajectory_aware_rrtstar mavplan_ellipsoid_sampler)
mavplan_test(test_drone test_drone.cpp)
mavplan_test(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli mavplan)
# `mavplan bench` end to end; needs ompl_benchmark_statistics (ompl-demos) and python3.
mavplan_test(test_bench test_bench.cpp)
add_dependencies(test_bench mavplan test_abort_planner mavplan_ompl_planners mavplan_uniform_sampler)
# Slurm (framework/bench/slurm): each test brings up a one-node cluster of its own
# (tools/slurm/local_cluster.sh); one at a time, as they share the machine's cores.
set(MAVPLAN_TEST_LOCK slurm_cluster)
mavplan_test(test_slurm test_slurm.cpp)
unset(MAVPLAN_TEST_LOCK)
add_dependencies(test_slurm mavplan mavplan_ompl_planners mavplan_drone_sim mavplan_map_rtree)
mavplan_test(test_bench_mission test_bench_mission.cpp)
add_dependencies(test_bench_mission mavplan mavplan_drone_sim mavplan_map_rtree mavplan_map_ringbuffer
  mavplan_map_octomap mavplan_ompl_planners)
mavplan_test(test_bench_mapping test_bench_mapping.cpp)
add_dependencies(test_bench_mapping mavplan mavplan_map_rtree mavplan_map_ringbuffer)
mavplan_test(test_world_generator test_world_generator.cpp)
add_dependencies(test_world_generator mavplan)  # runs the CLI too
mavplan_test(test_ellipsoid_sampler test_ellipsoid_sampler.cpp)
add_dependencies(test_ellipsoid_sampler mavplan_ellipsoid_sampler mavplan_ompl_planners)
# Map backends (plugins/map_*): one conformance suite over every backend, file filling, and the
# closed-form voxel tests against FCL.
mavplan_test(test_map_conformance test_map_conformance.cpp)
add_dependencies(test_map_conformance mavplan_map_rtree mavplan_map_ringbuffer mavplan_map_octomap)
mavplan_test(test_map_file test_map_file.cpp)
add_dependencies(test_map_file mavplan_map_rtree)
mavplan_test(test_voxel_geometry test_voxel_geometry.cpp)
mavplan_test(test_voxel_collision test_voxel_collision.cpp)
target_include_directories(test_voxel_geometry PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(test_voxel_collision PRIVATE ${PROJECT_SOURCE_DIR})
mavplan_test(test_astar test_astar.cpp)
add_dependencies(test_astar mavplan_astar)
mavplan_test(test_path_processing test_path_processing.cpp)
add_dependencies(test_path_processing mavplan_ompl_planners)
# The sampler is also compiled in, to test it on its own (plugins hide their symbols).
mavplan_test(test_trajectory_aware_rrtstar test_trajectory_aware_rrtstar.cpp
  ${PROJECT_SOURCE_DIR}/planners/trajectory_aware_rrtstar/trajectory_aware_sampler.cpp)
target_include_directories(test_trajectory_aware_rrtstar PRIVATE ${PROJECT_SOURCE_DIR}/planners/trajectory_aware_rrtstar)
add_dependencies(test_trajectory_aware_rrtstar mavplan_trajectory_aware_rrtstar mavplan_ellipsoid_sampler
  mavplan_ompl_planners)
# Replanning executive (issue 5).
mavplan_test(test_estimator test_estimator.cpp)
target_link_libraries(test_estimator PRIVATE mavplan_executive)
mavplan_test(test_command_generator test_command_generator.cpp)
target_link_libraries(test_command_generator PRIVATE mavplan_executive)
mavplan_test(test_motion_tracker test_motion_tracker.cpp)
mavplan_test(test_speed_profile test_speed_profile.cpp test_retreat.cpp)
target_link_libraries(test_speed_profile PRIVATE mavplan_executive)
target_link_libraries(test_motion_tracker PRIVATE mavplan_executive)
mavplan_test(test_track_lifecycle test_track_lifecycle.cpp test_prediction_score.cpp)
target_link_libraries(test_track_lifecycle PRIVATE mavplan_executive)
# Perception cloud pipeline (issue 4).
mavplan_test(test_cloud_pipeline test_cloud_pipeline.cpp)
target_link_libraries(test_cloud_pipeline PRIVATE mavplan_perception)
mavplan_test(test_executive test_executive.cpp)
mavplan_test(test_flight_record test_flight_record.cpp)
target_link_libraries(test_flight_record PRIVATE mavplan_executive)
mavplan_test(test_safety test_safety.cpp)
target_link_libraries(test_safety PRIVATE mavplan_executive)
mavplan_test(test_state_machine test_state_machine.cpp)
target_link_libraries(test_state_machine PRIVATE mavplan_executive)
mavplan_test(test_settings test_settings.cpp)
target_link_libraries(test_settings PRIVATE mavplan_executive)
target_link_libraries(test_executive PRIVATE mavplan_executive)
# Planners that misbehave (tests/plugins/misbehaving_planners.cpp) against solve(), the
# replanner and the executive.
mavplan_test(test_faults test_faults.cpp)
target_link_libraries(test_faults PRIVATE mavplan_executive)
add_dependencies(test_faults mavplan_drone_sim mavplan_map_rtree mavplan_ompl_planners)
mavplan_test(test_speed_cap test_speed_cap.cpp)
target_link_libraries(test_speed_cap PRIVATE mavplan_executive)
mavplan_test(test_plan_defences test_plan_defences.cpp)
target_link_libraries(test_plan_defences PRIVATE mavplan_executive)
add_dependencies(test_plan_defences test_misbehaving_planners mavplan_ompl_planners)
add_dependencies(test_executive mavplan_ompl_planners)
# The simulator (plugins/drone_sim): its library, and the plugin module for the catalog test.
foreach(t test_sim_world test_sim_lidar test_sim_vehicle test_sim_drone)
  mavplan_test(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE mavplan_sim)
endforeach()
add_dependencies(test_sim_drone mavplan_drone_sim)
# Plugin SDK (issue 7): install to a temporary prefix, build examples/ out of tree against it,
# run them through the installed CLI. Release-type builds only: the examples are built without
# sanitizers, which cannot link against a sanitized framework.
if(MAVPLAN_SANITIZE STREQUAL "")
  add_test(NAME sdk_install_and_examples
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sdk/test_sdk.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(sdk_install_and_examples PROPERTIES TIMEOUT 1200 LABELS sdk)
endif()
mavplan_test(test_fly test_fly.cpp)
target_link_libraries(test_fly PRIVATE mavplan_executive nlohmann_json::nlohmann_json)
add_dependencies(test_fly mavplan mavplan_drone_sim mavplan_map_rtree mavplan_ompl_planners mavplan_trajectory_aware_rrtstar
  mavplan_ellipsoid_sampler mavplan_uniform_sampler mavplan_astar)

# ROS 1 (plugins/drone_ros): conversions without a master; flights across a roscore each test
# starts on its own port (tests/ros_fixture.hpp).
if(MAVPLAN_ROS)
  mavplan_test(test_ros_codec test_ros_codec.cpp)
  target_link_libraries(test_ros_codec PRIVATE mavplan_ros_common)
  target_sources(test_ros_codec PRIVATE ${PROJECT_SOURCE_DIR}/plugins/drone_ros/src/ros_drone_config.cpp
    ${PROJECT_SOURCE_DIR}/plugins/drone_ros/src/viz.cpp)
  mavplan_test(test_ros_replay test_ros_replay.cpp)
  target_link_libraries(test_ros_replay PRIVATE mavplan_ros_common mavplan_perception mavplan_rosbag
    nlohmann_json::nlohmann_json)
  add_dependencies(test_ros_replay mavplan_ros mavplan_map_rtree)
  mavplan_test(test_ros_dji_bridge test_ros_dji_bridge.cpp)
  target_link_libraries(test_ros_dji_bridge PRIVATE mavplan_ros_common mavplan_dji_srv_headers)
  add_dependencies(test_ros_dji_bridge mavplan_dji_srv mavplan_ros)
  mavplan_test(test_ros_flight test_ros_flight.cpp)
  target_link_libraries(test_ros_flight PRIVATE mavplan_ros_common nlohmann_json::nlohmann_json)
  add_dependencies(test_ros_flight mavplan mavplan_ros mavplan_drone_ros mavplan_map_rtree mavplan_ompl_planners
    mavplan_trajectory_aware_rrtstar mavplan_ellipsoid_sampler)
endif()
