# mavplan_add_plugin(<name> SOURCES <src>... [LIBRARIES <lib>...])
# Builds a plugin library: a MODULE (loaded with dlopen, never linked against) with hidden
# symbol visibility, so only the entry points of MAVPLAN_DECLARE_PLUGIN are exported and two
# plugins can never clash over internal symbols.
function(mavplan_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(${name} MODULE ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mavplan::framework ${ARG_LIBRARIES})
  set_target_properties(${name} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${MAVPLAN_PLUGIN_OUTPUT_DIR})
  target_link_options(${name} PRIVATE -Wl,--no-undefined)
endfunction()
