# `cmake --install build --prefix P`: the CLI, libraries and plugins (installed where they are
# defined, by mavplan_install_library() and mavplan_add_plugin()), plus, from here, the public
# headers, the default configs and the CMake package for out-of-tree plugins and programs.
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/framework/include/mavplan
  DESTINATION ${MAVPLAN_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/include/mavplan/version.hpp
  DESTINATION ${MAVPLAN_INSTALL_INCLUDEDIR}/mavplan)

# The default registry and the example problems, worlds and bench files, with their relative
# paths intact. PlannerRegistry::defaultFile() finds <prefix>/share/mavplan/config/planners.yaml.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${MAVPLAN_INSTALL_CONFIGDIR})

install(EXPORT mavplanTargets NAMESPACE mavplan:: DESTINATION ${MAVPLAN_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mavplanConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/mavplanConfig.cmake
  INSTALL_DESTINATION ${MAVPLAN_INSTALL_CMAKEDIR}
  PATH_VARS MAVPLAN_INSTALL_PLUGINDIR MAVPLAN_INSTALL_CONFIGDIR MAVPLAN_INSTALL_BINDIR)
# 0.x: a new minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/mavplanConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/cmake/mavplanConfig.cmake
  ${PROJECT_BINARY_DIR}/cmake/mavplanConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/MavplanPlugin.cmake
  DESTINATION ${MAVPLAN_INSTALL_CMAKEDIR})
