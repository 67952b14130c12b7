# ROS 1 (issue 14): the RosDrone plugin and the mavplan_ros tool (sim-node). Built when
# MAVPLAN_ROS is on (the default when Debian's roscpp is found); nothing else includes a ROS
# header. ROS libraries come through pkg-config, as Debian ships them without catkin.
pkg_check_modules(MAVPLAN_ROS_LIBS REQUIRED IMPORTED_TARGET GLOBAL roscpp tf2_ros roscpp_serialization)
# rosbag: Debian's rosbag_storage.pc requires a `pluginlib` pkg-config module that Debian's
# pluginlib (an ament package) does not ship, so its libraries and the include directories its
# headers need (pluginlib, class_loader, rcpputils, rcutils, ament_index_cpp) are found by hand.
pkg_check_modules(MAVPLAN_TF2 REQUIRED IMPORTED_TARGET GLOBAL tf2)
add_library(mavplan_rosbag INTERFACE)
foreach(lib rosbag rosbag_storage roslz4 console_bridge)
  find_library(MAVPLAN_${lib}_LIBRARY ${lib} REQUIRED)
  target_link_libraries(mavplan_rosbag INTERFACE ${MAVPLAN_${lib}_LIBRARY})
endforeach()
foreach(dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(MAVPLAN_${dir}_INCLUDE ${dir} PATHS /usr/include/${dir} NO_DEFAULT_PATH REQUIRED)
  target_include_directories(mavplan_rosbag SYSTEM INTERFACE ${MAVPLAN_${dir}_INCLUDE})
endforeach()
target_link_libraries(mavplan_rosbag INTERFACE PkgConfig::MAVPLAN_TF2 PkgConfig::MAVPLAN_ROS_LIBS)

# The PointCloud2 codec and message conversions: the plugin, the tool, the tests and the fuzz
# target share them.
add_library(mavplan_ros_common STATIC
  src/cloud_codec.cpp
  src/conversions.cpp
  src/ros_clock.cpp
  src/ros_node.cpp
  src/realtime.cpp)
target_include_directories(mavplan_ros_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mavplan_ros_common PUBLIC mavplan::framework PkgConfig::MAVPLAN_ROS_LIBS)
set_target_properties(mavplan_ros_common PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)

mavplan_add_plugin(mavplan_drone_ros
  SOURCES src/plugin.cpp src/ros_drone.cpp src/ros_drone_config.cpp src/viz.cpp
  LIBRARIES mavplan_ros_common)
# Never unloaded: roscpp's threads (XML-RPC, poll, rosout) live to process exit.
target_link_options(mavplan_drone_ros PRIVATE -Wl,-z,nodelete)

# DJI Onboard-SDK-ROS 3.8's service types for `mavplan_ros dji-bridge`: the .srv interfaces in
# dji_sdk/srv, made into C++ headers by Debian's gencpp (ros-message-generation), as catkin
# would; the DJI package itself is not in Debian.
find_program(MAVPLAN_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH REQUIRED)
find_program(MAVPLAN_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)  # Debian's, with genmsg
set(MAVPLAN_DJI_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(MAVPLAN_DJI_HEADERS "")
foreach(srv SDKControlAuthority DroneTaskControl SetLocalPosRef)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/dji_sdk/srv/${srv}.srv)
  set(out ${MAVPLAN_DJI_GEN}/dji_sdk/${srv}.h)
  add_custom_command(OUTPUT ${out} ${MAVPLAN_DJI_GEN}/dji_sdk/${srv}Request.h ${MAVPLAN_DJI_GEN}/dji_sdk/${srv}Response.h
    COMMAND ${MAVPLAN_ROS_PYTHON} ${MAVPLAN_GENCPP} ${src} -p dji_sdk -o ${MAVPLAN_DJI_GEN}/dji_sdk
            -e /usr/share/gencpp
    DEPENDS ${src} VERBATIM
    COMMENT "gencpp dji_sdk/${srv}")
  list(APPEND MAVPLAN_DJI_HEADERS ${out})
endforeach()
add_custom_target(mavplan_dji_srv DEPENDS ${MAVPLAN_DJI_HEADERS})
add_library(mavplan_dji_srv_headers INTERFACE)  # who links it must also add_dependencies(... mavplan_dji_srv)
target_include_directories(mavplan_dji_srv_headers SYSTEM INTERFACE ${MAVPLAN_DJI_GEN})

add_executable(mavplan_ros tool/main.cpp tool/sim_node.cpp tool/replay.cpp tool/dji_bridge.cpp tool/command_probe.cpp)
target_link_libraries(mavplan_ros PRIVATE mavplan_ros_common mavplan_sim mavplan_perception mavplan_bench
  mavplan_rosbag mavplan_dji_srv_headers CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(mavplan_ros PRIVATE ${PROJECT_SOURCE_DIR}/framework/bench)
add_dependencies(mavplan_ros mavplan_dji_srv)
install(TARGETS mavplan_ros RUNTIME DESTINATION ${MAVPLAN_INSTALL_BINDIR})
