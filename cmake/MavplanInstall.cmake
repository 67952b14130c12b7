# Installation layout and helpers. The install tree has the same shape as the build tree
# (bin/, lib/, lib/mavplan/plugins/), so the paths the framework derives from the location of
# libmavplan_framework.so (plugin directory, <prefix>/share/mavplan/config) work in both.
# The layout is fixed on purpose (no lib64 or lib/<multiarch>): the framework finds its plugins
# and configs relative to its own library.
set(MAVPLAN_INSTALL_BINDIR bin)
set(MAVPLAN_INSTALL_LIBDIR lib)
set(MAVPLAN_INSTALL_INCLUDEDIR include)
set(MAVPLAN_INSTALL_PLUGINDIR lib/mavplan/plugins)
set(MAVPLAN_INSTALL_CONFIGDIR share/mavplan/config)
set(MAVPLAN_INSTALL_CMAKEDIR lib/cmake/mavplan)

# The std::string ABI the framework is built with. The installed package forces the same one on
# every consumer, because std::string crosses the plugin boundary (the loader checks it too).
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("#include <string>
#if !_GLIBCXX_USE_CXX11_ABI
#error old std::string ABI
#endif
int main() { return 0; }" MAVPLAN_HAS_CXX11_ABI)
if(MAVPLAN_HAS_CXX11_ABI)
  set(MAVPLAN_CXX11_ABI 1)
else()
  set(MAVPLAN_CXX11_ABI 0)
endif()

# mavplan_install_library(<target>)
# Installs a framework SHARED library into lib/ and exports it from the CMake package as
# mavplan::<name without the mavplan_ prefix> (mavplan_world_io -> mavplan::world_io). Its
# public headers must live under framework/include/mavplan/ (installed as a whole), and its
# target_include_directories must wrap source- and build-tree paths in $<BUILD_INTERFACE:...>.
# Idempotent: a library may be installed both where it is defined and where a caller of it
# (the CLI) is, without being exported twice.
function(mavplan_install_library target)
  get_property(installed GLOBAL PROPERTY MAVPLAN_INSTALLED_LIBRARIES)
  if(target IN_LIST installed)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY MAVPLAN_INSTALLED_LIBRARIES ${target})
  string(REGEX REPLACE "^mavplan_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  # Consumers need C++17 (std::optional, std::variant in the public headers).
  target_compile_features(${target} PUBLIC cxx_std_17)
  install(TARGETS ${target} EXPORT mavplanTargets
    LIBRARY DESTINATION ${MAVPLAN_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${MAVPLAN_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${MAVPLAN_INSTALL_BINDIR}
    INCLUDES DESTINATION ${MAVPLAN_INSTALL_INCLUDEDIR})
endfunction()
