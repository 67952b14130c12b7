// Planning queries end to end: every stock planner solves the example worlds with paths that an
// independent analytic checker finds collision-free; bad queries fail clearly.
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/util/Console.h>

#include "analytic_world.hpp"
#include "stock_registry.hpp"
#include "test_helpers.hpp"

using namespace mavplan;
using mavplan::test::messageOf;
using mavplan::test::sourceConfig;
using mavplan::test::writeTestFile;

namespace {

const PlannerRegistry& registry() { return mavplan::test::stockRegistry(); }

// Planners that stop at their first solution get a generous limit (sanitizer builds run A*
// ~20x slower); anytime instances would use all of it, so they get a short one.
PlanResult planWith(const std::string& planner, const PlanningProblem& problem, double time_limit_s = 0.0) {
  if (time_limit_s == 0.0)
    time_limit_s = registry().planner(planner).termination == Termination::FirstSolution ? 60.0 : 2.0;
  PlanRequest request;
  request.planner_id = planner;
  request.time_limit_s = time_limit_s;
  return plan(registry(), problem, request);
}

// The solution starts at the start, ends at the goal and is free by the analytic oracle,
// sampled every millimetre.
void expectSolvedAndFree(const PlanResult& r, const PlanningProblem& problem,
                         const std::string& problem_file) {
  ASSERT_TRUE(r.solved) << r.planner_id << " on " << problem_file << ": " << r.status;
  ASSERT_TRUE(r.exact);
  ASSERT_GE(r.waypoints.size(), 2u);
  EXPECT_LT((r.waypoints.front() - problem.start).norm(), 1e-9);
  EXPECT_LT((r.waypoints.back() - problem.goal).norm(), 1e-6);
  EXPECT_NEAR(r.length_m, pathLength(r.waypoints), 1e-9);
  const auto truth = mavplan::test::AnalyticWorld::fromProblemFile(problem_file);
  const auto check = truth.checkPath(r.waypoints, problem.robot, 1e-3);
  EXPECT_TRUE(check.free) << r.planner_id << " on " << problem_file << ": " << check.describe();
}

}  // namespace

class EveryStockPlanner : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryStockPlanner, SolvesThePrimitiveWorldWithACollisionFreePath) {
  const std::string file = sourceConfig("problems/boxes.yaml");
  const PlanningProblem problem = loadProblem(file);
  expectSolvedAndFree(planWith(GetParam(), problem), problem, file);
}

INSTANTIATE_TEST_SUITE_P(Planning, EveryStockPlanner,
                         ::testing::Values("improved_rrtstar", "improved_rrtconnect", "astar",
                                           "rrtstar_ellipsoid", "rrtconnect_ellipsoid", "rrtconnect", "rrt",
                                           "rrtstar", "rrtstar_uniform", "rrtstar_anytime",
                                           "informed_rrtstar", "sorrtstar", "bitstar", "prmstar",
                                           "lazyprmstar", "fmtstar"));

class EveryExampleProblem : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryExampleProblem, IsSolvedCollisionFreeByTreeAndOptimalPlanners) {
  const std::string file = sourceConfig("problems/" + GetParam());
  const PlanningProblem problem = loadProblem(file);
  for (const char* planner :
       {"improved_rrtstar", "improved_rrtconnect", "astar", "rrtconnect", "rrtstar", "bitstar"})
    expectSolvedAndFree(planWith(planner, problem), problem, file);
}

INSTANTIATE_TEST_SUITE_P(Planning, EveryExampleProblem,
                         ::testing::Values("boxes.yaml", "forest.yaml", "wall_box_robot.yaml", "octomap.yaml",
                                           "point_cloud.yaml"));

TEST(Planning, RegistryPlannersCoverEveryConfiguredId) {
  // Keeps the parameter list above honest: a planner added to planners.yaml must be tested.
  std::vector<std::string> tested = {"improved_rrtstar",
                                     "improved_rrtconnect",
                                     "astar",
                                     "rrtstar_ellipsoid",
                                     "rrtconnect_ellipsoid",
                                     "rrtconnect",
                                     "rrt",
                                     "rrtstar",
                                     "rrtstar_uniform",
                                     "rrtstar_anytime",
                                     "informed_rrtstar",
                                     "sorrtstar",
                                     "bitstar",
                                     "prmstar",
                                     "lazyprmstar",
                                     "fmtstar"};
  std::sort(tested.begin(), tested.end());
  auto ids = registry().plannerIds();
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, tested);
}

TEST(Planning, OccupiedStartAndGoalAreClearErrorsNamingTheObstacle) {
  PlanningProblem problem = loadProblem(sourceConfig("problems/boxes.yaml"));
  problem.start = Vec3(5, 5, 4);  // inside the slab
  auto msg = messageOf<PlanningQueryError>([&] { planWith("rrtconnect", problem); });
  EXPECT_CONTAINS(msg, "start (5, 5, 4) is occupied");
  EXPECT_CONTAINS(msg, "box");
  try {
    planWith("rrtconnect", problem);
  } catch (const PlanningQueryError& e) {
    EXPECT_EQ(e.code(), PlanningQueryError::Code::StartOccupied);
  }
  problem = loadProblem(sourceConfig("problems/boxes.yaml"));
  problem.goal = Vec3(5.3, 5, 4);  // the robot sphere reaches into the slab's face
  msg = messageOf<PlanningQueryError>([&] { planWith("rrtstar", problem); });
  EXPECT_CONTAINS(msg, "goal (5.3, 5, 4) is occupied");
  try {
    planWith("rrtstar", problem);
  } catch (const PlanningQueryError& e) {
    EXPECT_EQ(e.code(), PlanningQueryError::Code::GoalOccupied);
  }
}

TEST(Planning, OutOfBoundsEndpointsAreClearErrors) {
  PlanningProblem problem = loadProblem(sourceConfig("problems/boxes.yaml"));
  problem.goal = Vec3(11, 5, 5);
  try {
    planWith("rrtconnect", problem);
    ADD_FAILURE() << "expected an error";
  } catch (const PlanningQueryError& e) {
    EXPECT_EQ(e.code(), PlanningQueryError::Code::GoalOutOfBounds);
    EXPECT_CONTAINS(e.what(), "outside the world bounds");
  }
}

TEST(Planning, UnreachableGoalEndsAtTheTimeLimitUnsolved) {
  const std::string file = writeTestFile("unreachable.yaml", mavplan::test::enclosedGoalProblem());
  const PlanningProblem problem = loadProblem(file);
  for (const char* planner : {"rrtconnect", "rrtstar", "prmstar", "bitstar"}) {
    const PlanResult r = planWith(planner, problem, 0.3);
    EXPECT_FALSE(r.solved) << planner;
    EXPECT_FALSE(r.exact) << planner;
    // Whatever OMPL returns (an approximate path or nothing) must still be collision-free.
    if (!r.waypoints.empty()) {
      const auto check =
          mavplan::test::AnalyticWorld::fromProblemFile(file).checkPath(r.waypoints, problem.robot);
      EXPECT_TRUE(check.free) << planner << ": " << check.describe();
    }
  }
}

TEST(Planning, PairedSamplerIsTheOneDrawingSamples) {
  const PlanningProblem problem = loadProblem(sourceConfig("problems/forest.yaml"));
  const PlanResult paired = planWith("rrtstar_uniform", problem);
  EXPECT_TRUE(paired.solved);
  EXPECT_EQ(paired.sampler_id, "uniform");
  EXPECT_GT(paired.sampler_samples, 0u);
  const PlanResult unpaired = planWith("rrtstar", problem);
  EXPECT_TRUE(unpaired.sampler_id.empty());
  EXPECT_EQ(unpaired.sampler_samples, 0u);
}

TEST(Planning, TimeLimitTerminationKeepsImprovingUntilTheLimit) {
  const PlanningProblem problem = loadProblem(sourceConfig("problems/forest.yaml"));
  const PlanResult anytime = planWith("rrtstar_anytime", problem, 0.3);
  EXPECT_TRUE(anytime.solved);
  EXPECT_GE(anytime.time_s, 0.29);  // a lower bound only: a busy machine makes it longer, never shorter
}
