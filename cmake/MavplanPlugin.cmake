# mavplan_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...]
#                    [OUTPUT_DIRECTORY <dir>] [INSTALL_DESTINATION <dir>] [NO_INSTALL])
# Builds a plugin library: a MODULE (loaded with dlopen, never linked against) with hidden
# symbol visibility, so only the entry points of MAVPLAN_DECLARE_PLUGIN are exported and two
# plugins can never clash over internal symbols. Linked with -Wl,--no-undefined, so a library
# missing from LIBRARIES is a link error here, not a load error later.
#
# The same file serves the mavplan build and, installed with the CMake package
# (find_package(mavplan)), plugins built out of tree:
#   OUTPUT_DIRECTORY     where the .so is written; default: the mavplan build's plugin directory
#                        in tree, <build>/plugins out of tree (point plugin_path or
#                        $MAVPLAN_PLUGIN_PATH there)
#   INSTALL_DESTINATION  where `cmake --install` puts it; default lib/mavplan/plugins under the
#                        install prefix, where the framework of that prefix finds it by default
#   NO_INSTALL           build only
function(mavplan_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY;INSTALL_DESTINATION" "SOURCES;LIBRARIES" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "mavplan_add_plugin(${name}): unknown arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "mavplan_add_plugin(${name}): SOURCES is required")
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    if(MAVPLAN_PLUGIN_OUTPUT_DIR)
      set(ARG_OUTPUT_DIRECTORY ${MAVPLAN_PLUGIN_OUTPUT_DIR})
    else()
      set(ARG_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/plugins)
    endif()
  endif()
  if(NOT ARG_INSTALL_DESTINATION)
    set(ARG_INSTALL_DESTINATION lib/mavplan/plugins)
  endif()
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mavplan::framework ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  # Not in the fuzz build: clang links its sanitizer runtime into executables only, so a
  # sanitized module leaves the runtime's symbols for the fuzzer executable to provide.
  if(NOT MAVPLAN_FUZZ)
    target_link_options(${name} PRIVATE -Wl,--no-undefined)
  endif()
  if(NOT ARG_NO_INSTALL)
    install(TARGETS ${name} LIBRARY DESTINATION ${ARG_INSTALL_DESTINATION})
  endif()
  # Every plugin so far, in order: the mavplan build takes the stock ones for mavplan_runtime.
  set_property(GLOBAL APPEND PROPERTY MAVPLAN_PLUGIN_TARGETS ${name})
endfunction()
