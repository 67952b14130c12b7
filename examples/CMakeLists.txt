# In-tree examples. (Out-of-tree plugin examples built against an installed mavplan come with
# the plugin SDK: see the README's Status.)
add_executable(plan_one_query plan_one_query.cpp)
target_link_libraries(plan_one_query PRIVATE mavplan::world_io)
target_compile_definitions(plan_one_query PRIVATE
  MAVPLAN_EXAMPLE_PROBLEM="${PROJECT_SOURCE_DIR}/config/problems/forest.yaml")
