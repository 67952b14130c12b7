# An out-of-tree planner plugin: builds against an installed mavplan only.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/mavplan/prefix
#   cmake --build build
# writes build/plugins/libexample_greedy_rrt.so (planners.yaml's plugin_path points there).
cmake_minimum_required(VERSION 3.22)
project(example_greedy_rrt LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(mavplan 0.1 REQUIRED)

mavplan_add_plugin(example_greedy_rrt SOURCES plugin.cpp greedy_rrt.cpp)
target_compile_options(example_greedy_rrt PRIVATE -Wall -Wextra)
