include(GoogleTest)

# Test data written at build time lives here (never in the source tree).
set(MAVPLAN_TEST_DATA_DIR ${PROJECT_BINARY_DIR}/test_data)
file(MAKE_DIRECTORY ${MAVPLAN_TEST_DATA_DIR})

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
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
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
mavplan_test(test_registry test_registry.cpp)
mavplan_test(test_planning test_planning.cpp)
mavplan_test(test_drone test_drone.cpp)
mavplan_test(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(test_cli mavplan)
mavplan_test(test_world_generator test_world_generator.cpp)
add_dependencies(test_world_generator mavplan)  # runs the CLI too
mavplan_test(test_ellipsoid_sampler test_ellipsoid_sampler.cpp)
add_dependencies(test_ellipsoid_sampler mavplan_ellipsoid_sampler mavplan_ompl_planners)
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
