# plan_one_query: the framework as a library, one query without the CLI. Built in tree with
# mavplan, or on its own against an installed mavplan:
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=/path/to/mavplan/prefix
# gaussian_sampler/ and custom_planner/ are separate out-of-tree projects (see their READMEs).
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.22)
  project(mavplan_plan_one_query LANGUAGES CXX)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(mavplan 0.1 REQUIRED)
  set(example_problem ${MAVPLAN_CONFIG_DIR}/problems/forest.yaml)  # installed with mavplan
else()
  set(example_problem ${PROJECT_SOURCE_DIR}/config/problems/forest.yaml)
endif()

add_executable(plan_one_query plan_one_query.cpp)
target_link_libraries(plan_one_query PRIVATE mavplan::world_io)
target_compile_definitions(plan_one_query PRIVATE MAVPLAN_EXAMPLE_PROBLEM="${example_problem}")
