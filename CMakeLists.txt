cmake_minimum_required(VERSION 3.22)
project(mavplan VERSION 0.1.0 LANGUAGES CXX)

# Plugin ABI version: see framework/include/mavplan/version.hpp.in for when to bump it.
set(MAVPLAN_PLUGIN_ABI_VERSION 4)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Sanitizers for the test suite: -DMAVPLAN_SANITIZE=address (ASan + UBSan) or thread (TSan).
set(MAVPLAN_SANITIZE "" CACHE STRING "Sanitizer: '', address or thread")
if(MAVPLAN_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # Eigen turns to its own offset-storing aligned malloc when it sees __SANITIZE_ADDRESS__, but
  # Debian's PCL/FCL were built with plain malloc: both inline the same weak symbols
  # (Eigen::internal::aligned_malloc/free), the loader binds some of PCL's calls to ours, and
  # PCL frees with free() what our copy allocated (ASan bad-free inside RANSAC). glibc and ASan
  # both return 16-byte aligned memory on x86_64, so tell Eigen so and match the libraries.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
elseif(MAVPLAN_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT MAVPLAN_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MAVPLAN_SANITIZE must be '', 'address' or 'thread', not '${MAVPLAN_SANITIZE}'")
endif()

# libFuzzer targets (tests/fuzz/, tools/fuzz.sh): clang only; everything instrumented for
# coverage and built with ASan + UBSan.
option(MAVPLAN_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(MAVPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MAVPLAN_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT MAVPLAN_SANITIZE STREQUAL "")
    message(FATAL_ERROR "MAVPLAN_FUZZ brings its own sanitizers: leave MAVPLAN_SANITIZE empty")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)  # see MAVPLAN_SANITIZE=address above
  add_link_options(-fsanitize=address,undefined)
endif()

# ccache makes CI rebuilds on a reused machine cheap; harmless when absent.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)

# Build tree mirrors the install tree, so the default plugin directory
# (<dir of libmavplan_framework.so>/mavplan/plugins) works in both.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(MAVPLAN_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/mavplan/plugins)
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib;$ORIGIN/../..")

find_package(ompl REQUIRED)
find_package(fcl REQUIRED)
find_package(octomap REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
# PCL: its CMake config pulls in VTK, whose Debian config then fails on a missing MPI target,
# and takes seconds to run. We need only a few PCL libraries, so locate them directly.
find_path(PCL_INCLUDE_DIRS pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.11 REQUIRED)
set(PCL_LIBRARIES "")
foreach(component common io filters segmentation sample_consensus search kdtree)
  find_library(PCL_${component}_LIBRARY pcl_${component} REQUIRED)
  list(APPEND PCL_LIBRARIES ${PCL_${component}_LIBRARY})
endforeach()

# ROS 1 (plugins/drone_ros): on by default when Debian's roscpp is there (tools/deps.sh installs
# it); -DMAVPLAN_ROS=OFF builds without. The core never includes a ROS header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MAVPLAN_ROS_PROBE QUIET roscpp tf2_ros)
option(MAVPLAN_ROS "Build the ROS 1 drone plugin and the mavplan_ros tool" ${MAVPLAN_ROS_PROBE_FOUND})
if(MAVPLAN_ROS AND NOT MAVPLAN_ROS_PROBE_FOUND)
  message(FATAL_ERROR "MAVPLAN_ROS=ON but roscpp/tf2_ros were not found: run tools/deps.sh or pass -DMAVPLAN_ROS=OFF")
endif()
message(STATUS "mavplan: ROS 1 parts (plugins/drone_ros): ${MAVPLAN_ROS}")

include(cmake/MavplanPlugin.cmake)
include(cmake/MavplanInstall.cmake)  # mavplan_install_library()

add_subdirectory(framework)
add_subdirectory(planners)
add_subdirectory(samplers)
add_subdirectory(plugins)
# What the main job (tools/run.sh: `mavplan fly`) needs: the CLI and the stock plugins, not
# the tests and examples (a third of the build's targets and most of its time).
get_property(MAVPLAN_STOCK_PLUGINS GLOBAL PROPERTY MAVPLAN_PLUGIN_TARGETS)
add_custom_target(mavplan_runtime DEPENDS mavplan ${MAVPLAN_STOCK_PLUGINS})
add_subdirectory(examples)
include(cmake/MavplanPackage.cmake)  # install rules + the CMake package (after every target)

if(MAVPLAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
