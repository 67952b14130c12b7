# The bench library: every kind of `mavplan bench` (planning, mapping, mission) over one
# process pool, found through the kind -> factory map of kind.cpp; the CLI's bench command only
# parses options. And the standalone benchmark programs (tools/). See README.md.
add_library(mavplan_bench STATIC
  kind.cpp
  common/common.cpp
  common/process_pool.cpp
  common/plots.cpp
  planning/kind.cpp
  planning/spec.cpp
  planning/run.cpp
  planning/pool.cpp
  planning/output.cpp
  planning/summary.cpp
  planning/ompl_log.cpp
  planning/plots.cpp
  mapping/kind.cpp
  mapping/mapping.cpp
  mapping/sweep.cpp
  mission/kind.cpp
  mission/sweep.cpp
  mission/output.cpp
  slurm/shell.cpp
  slurm/submission.cpp
  slurm/submit.cpp
  slurm/collect.cpp
)
target_include_directories(mavplan_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mavplan_bench
  PUBLIC mavplan_framework mavplan_world_io mavplan_perception mavplan_executive
  PRIVATE nlohmann_json::nlohmann_json)

# Standalone programs, each timing one layer in one process.
add_executable(mavplan_map_bench tools/map_bench_main.cpp)  # the mapping benchmark, no child processes
target_link_libraries(mavplan_map_bench PRIVATE mavplan_bench)
target_compile_definitions(mavplan_map_bench PRIVATE MAVPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(mavplan_perception_bench tools/pipeline_bench.cpp)  # pipeline stages on liboctomap's scan
target_link_libraries(mavplan_perception_bench PRIVATE mavplan_perception mavplan_world_io)
add_executable(mavplan_sim_bench tools/sim_bench.cpp)  # lidar ray casting (target from plugins/drone_sim)
target_link_libraries(mavplan_sim_bench PRIVATE mavplan_sim)
# The textbook OMPL setup (grid dilated once, discrete motion checks, plain A*): the reference
# mavplan's planning times are compared with in docs/bench/voxel. Independent of mavplan's code.
add_executable(mavplan_textbook_ompl tools/textbook_ompl.cpp)
target_include_directories(mavplan_textbook_ompl PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mavplan_textbook_ompl PRIVATE ${OMPL_LIBRARIES} ${OCTOMAP_LIBRARIES} yaml-cpp Eigen3::Eigen CLI11::CLI11)
# isFree / isSegmentFree: the voxel grid against FCL on one world (Google Benchmark).
find_package(benchmark REQUIRED)
add_executable(mavplan_collision_bench tools/collision_bench.cpp)
target_link_libraries(mavplan_collision_bench PRIVATE mavplan_framework mavplan_world_io benchmark::benchmark)
