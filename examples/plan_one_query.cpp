// Using mavplan as a library, without the CLI: load the default planner registry and a problem
// file, plan once with the paper's improved RRT*, and print the smoothed path.
//
//   build/bin/plan_one_query [PROBLEM.yaml] [PLANNER_ID]
//
// Built in tree with mavplan, or against an installed mavplan (see examples/CMakeLists.txt):
//   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=$HOME/mavplan && cmake --build build-example
// The installed build uses the installed registry (<prefix>/share/mavplan/config/planners.yaml).
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/util/Console.h>

#include <iostream>

int main(int argc, char** argv) {
  const std::string problem_file = argc > 1 ? argv[1] : MAVPLAN_EXAMPLE_PROBLEM;
  const std::string planner_id = argc > 2 ? argv[2] : "improved_rrtstar";
  mavplan::seedRandom(42);  // before any planner exists, or OMPL ignores it
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  try {
    const auto registry = mavplan::PlannerRegistry::fromFile(mavplan::PlannerRegistry::defaultFile());
    const auto problem = mavplan::loadProblem(problem_file);
    mavplan::PlanRequest request;
    request.planner_id = planner_id;
    request.time_limit_s = 1.0;
    const auto result = mavplan::plan(registry, problem, request);
    std::cout << result.planner_id << ": " << (result.solved ? "solved" : "not solved") << " in "
              << result.time_s * 1e3 << " ms, smoothed length " << result.metrics.smoothed_length_m << " m\n";
    for (const auto& p : result.smoothed_waypoints)
      std::cout << p.x() << " " << p.y() << " " << p.z() << "\n";
    return result.solved ? 0 : 1;
  } catch (const mavplan::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
