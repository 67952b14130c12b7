# An out-of-tree sampler plugin: builds against an installed mavplan only.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/mavplan/prefix
#   cmake --build build
# writes build/plugins/libexample_gaussian_sampler.so (planners.yaml's plugin_path points there).
cmake_minimum_required(VERSION 3.22)
project(example_gaussian_sampler LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Brings mavplan::framework, its dependencies (OMPL, Eigen, yaml-cpp) and mavplan_add_plugin().
find_package(mavplan 0.1 REQUIRED)

mavplan_add_plugin(example_gaussian_sampler SOURCES gaussian_sampler.cpp)
target_compile_options(example_gaussian_sampler PRIVATE -Wall -Wextra)
