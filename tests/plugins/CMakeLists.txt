# Plugin libraries that exercise one loader case each. They are written to
# ${PROJECT_BINARY_DIR}/test_plugins (MAVPLAN_TEST_PLUGIN_DIR in the tests), never to the real
# plugin directory, so no catalog outside the tests ever sees them.
#
#   test_plugins/libtest_good.so             test::GoodSampler, test::GoodPlanner
#   test_plugins/libtest_not_a_plugin.so     a shared library without the entry points
#   test_plugins/libtest_wrong_abi.so        ABI version MAVPLAN_PLUGIN_ABI_VERSION + 100
#   test_plugins/libtest_wrong_ompl.so       built against "OMPL 0.0.1"
#   test_plugins/libtest_wrong_cxx11_abi.so  the other std::string ABI
#   test_plugins/libtest_undefined_symbol.so needs a function no library defines
#   test_plugins/dup_inside/libtest_duplicate_inside.so  offers test::DupInside twice
#   test_plugins/dup1/libtest_duplicate_a.so test::DupSampler
#   test_plugins/dup2/libtest_duplicate_b.so test::DupSampler again
#   test_plugins/abort/libtest_abort_planner.so test::AbortPlanner (solve() aborts), test::MemoryHogPlanner
#   test_plugins/misbehaving/libtest_misbehaving_planners.so  throwing, garbage-returning, hanging planners
set(MAVPLAN_TEST_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/test_plugins)

# GCC gives some template statics of libstdc++ (e.g. the tag of std::make_shared) the binding
# STB_GNU_UNIQUE. Once the dynamic linker binds such a symbol to a dlopen()ed library it marks the
# library NODELETE, and dlclose() no longer unmaps it. Whether that happens depends on how the
# symbol ends up referenced, so the test plugins, whose unloading the lifetime tests observe, are
# built without unique symbols.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(MAVPLAN_TEST_PLUGIN_OPTIONS -fno-gnu-unique)
endif()

# A well-formed plugin (same flags as mavplan_add_plugin) written to `output_dir`.
function(mavplan_add_test_plugin name source output_dir)
  add_library(${name} MODULE ${source})
  target_link_libraries(${name} PRIVATE mavplan::framework)
  set_target_properties(${name} PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${output_dir})
  target_compile_options(${name} PRIVATE ${MAVPLAN_TEST_PLUGIN_OPTIONS})
  target_link_options(${name} PRIVATE -Wl,--no-undefined)
  list(APPEND MAVPLAN_TEST_PLUGINS ${name})
  set(MAVPLAN_TEST_PLUGINS ${MAVPLAN_TEST_PLUGINS} PARENT_SCOPE)
endfunction()

set(MAVPLAN_TEST_PLUGINS "")
mavplan_add_test_plugin(test_good good.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR})
mavplan_add_test_plugin(test_not_a_plugin not_a_plugin.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR})
mavplan_add_test_plugin(test_wrong_abi wrong_abi.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR})
mavplan_add_test_plugin(test_wrong_ompl wrong_ompl.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR})
mavplan_add_test_plugin(test_wrong_cxx11_abi wrong_cxx11_abi.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR})
mavplan_add_test_plugin(test_duplicate_inside duplicate_inside.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR}/dup_inside)
mavplan_add_test_plugin(test_duplicate_a duplicate_a.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR}/dup1)
mavplan_add_test_plugin(test_duplicate_b duplicate_b.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR}/dup2)
# Misbehaving planners for the bench's failure handling (crash, memory cap).
mavplan_add_test_plugin(test_abort_planner abort_planner.cpp ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR}/abort)
# Planners that throw, return garbage or never return, for the executive's and plan()'s defences.
mavplan_add_test_plugin(test_misbehaving_planners misbehaving_planners.cpp
  ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR}/misbehaving)

# Links although a symbol stays undefined (so no --no-undefined); dlopen(RTLD_NOW) then fails.
add_library(test_undefined_symbol MODULE undefined_symbol.cpp)
target_link_libraries(test_undefined_symbol PRIVATE mavplan::framework)
target_compile_options(test_undefined_symbol PRIVATE ${MAVPLAN_TEST_PLUGIN_OPTIONS})
set_target_properties(test_undefined_symbol PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${MAVPLAN_TEST_PLUGIN_OUTPUT_DIR})
list(APPEND MAVPLAN_TEST_PLUGINS test_undefined_symbol)

# Every test plugin; tests that load them depend on this target.
add_custom_target(mavplan_test_plugins)
add_dependencies(mavplan_test_plugins ${MAVPLAN_TEST_PLUGINS})
