// solve(): the one way plan(), the replanner, the bench and the registry's probe run a planner.
// Termination rules, the improvement callback, the extra stop condition and post-processing.
#include <mavplan/ompl_collision.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/solve.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/util/Console.h>

#include "stock_registry.hpp"
#include "test_helpers.hpp"

#include <gtest/gtest.h>

using namespace mavplan;
using mavplan::test::sourceConfig;

namespace {

const PlannerRegistry& registry() { return mavplan::test::stockRegistry(); }

struct Query {
  PlanningProblem problem = loadProblem(sourceConfig("problems/boxes.yaml"));
  PlanningContext context = makePlanningContext(problem);
  ConfiguredPlanner make(const std::string& id) const {
    return registry().makePlanner(
        id, makeSpaceInformation(problem.world.bounds, problem.world.obstacles, problem.robot), context);
  }
};

}  // namespace

TEST(Solve, FirstSolutionStopsAtTheFirstExactPathAndReportsItWhole) {
  Query q;
  ConfiguredPlanner planner = q.make("rrtstar");
  SolveRequest request;
  request.time_limit_s = 60.0;  // never reached: the first solution ends the solve
  request.metrics = true;
  const SolveResult r = solve(planner, q.context, request);
  ASSERT_TRUE(r.exact) << r.status;
  EXPECT_FALSE(r.approximate);
  EXPECT_LT(r.time_s, 60.0);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_LT((r.path.front() - q.problem.start).norm(), 1e-9);
  EXPECT_LT((r.path.back() - q.problem.goal).norm(), 1e-6);
  EXPECT_NEAR(r.length_m, pathLength(r.path), 1e-9);
  EXPECT_NEAR(r.cost, r.length_m, 1e-6);  // a path-length objective
  ASSERT_TRUE(r.smoothed.has_value());
  ASSERT_TRUE(r.metrics.has_value());
  EXPECT_NEAR(r.metrics->length_m, r.length_m, 1e-9);
  EXPECT_EQ(r.metrics->smoothing, r.smoothed->used);
}

TEST(Solve, TimeLimitKeepsImprovingAndReportsEachImprovementInOrder) {
  Query q;
  ConfiguredPlanner planner = q.make("rrtstar");
  std::vector<std::pair<double, double>> improvements;
  SolveRequest request;
  request.termination = Termination::TimeLimit;
  request.time_limit_s = 0.3;
  request.on_improvement = [&](double t, double cost) { improvements.emplace_back(t, cost); };
  const SolveResult r = solve(planner, q.context, request);
  ASSERT_TRUE(r.exact) << r.status;
  EXPECT_GE(r.time_s, 0.3 * 0.9);  // used the budget
  ASSERT_FALSE(improvements.empty());
  for (std::size_t i = 1; i < improvements.size(); ++i) {
    EXPECT_GE(improvements[i].first, improvements[i - 1].first);
    EXPECT_LE(improvements[i].second, improvements[i - 1].second + 1e-9);
  }
  EXPECT_NEAR(improvements.back().second, r.cost, 1e-6);
}

TEST(Solve, StopWhenEndsTheSolveWithoutASolution) {
  Query q;
  ConfiguredPlanner planner = q.make("rrtstar");
  SolveRequest request;
  request.time_limit_s = 60.0;
  request.stop_when = [] { return true; };
  const SolveResult r = solve(planner, q.context, request);
  EXPECT_FALSE(r.exact);
  EXPECT_LT(r.time_s, 60.0);
}

TEST(Solve, WithoutSmoothingThereIsOnlyTheRawPath) {
  Query q;
  ConfiguredPlanner planner = q.make("rrtconnect");
  SolveRequest request;
  request.time_limit_s = 60.0;
  request.smooth = false;
  request.metrics = true;  // needs smoothing: not computed
  const SolveResult r = solve(planner, q.context, request);
  ASSERT_TRUE(r.exact) << r.status;
  EXPECT_FALSE(r.path.empty());
  EXPECT_FALSE(r.smoothed.has_value());
  EXPECT_FALSE(r.metrics.has_value());
}

TEST(Solve, CountsTheDrawsFromTheConfiguredSampler) {
  Query q;
  ConfiguredPlanner planner = q.make("improved_rrtstar");
  ASSERT_FALSE(planner.sampler_usage.sampler_id.empty());
  SolveRequest request;
  request.time_limit_s = 60.0;
  const SolveResult r = solve(planner, q.context, request);
  ASSERT_TRUE(r.exact) << r.status;
  EXPECT_GT(r.sampler_samples, 0u);
  EXPECT_EQ(r.sampler_samples, *planner.sampler_usage.samples);
}
