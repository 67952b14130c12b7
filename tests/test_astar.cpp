// mavplan::AStar through the plugin loader: optimal lattice lengths on hand-built grids (free
// space, a wall, no corner cutting, a wall thinner than a voxel), collision-free paths by the
// analytic oracle, exact endpoints, and clear failures.
#include <mavplan/ompl_collision.hpp>
#include <mavplan/planner_report.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>
#include <mavplan/world_loader.hpp>

#include <octomap/OcTree.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <map>
#include <queue>
#include <random>

#include "analytic_world.hpp"
#include "test_helpers.hpp"

using namespace mavplan;
namespace ob = ompl::base;
using mavplan::test::sourceConfig;
using mavplan::test::writeTestFile;

namespace {

const double kSqrt2 = std::sqrt(2.0), kSqrt3 = std::sqrt(3.0);

const PluginCatalog& catalog() {
  static const PluginCatalog c = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    return PluginCatalog(PluginCatalog::searchPath());
  }();
  return c;
}

// The same obstacles in FclWorld (what the planner sees) and AnalyticWorld (the oracle).
struct Scene {
  Scene(const Aabb& b, double resolution_m, const RobotBody& robot)
      : world(std::make_shared<FclWorld>(resolution_m)), bounds(b), body(robot) {
    truth.bounds = b;
  }
  void addBox(const Vec3& center, const Vec3& size) {
    world->addBox(center, size);
    truth.addBox(center, size);
  }
  std::shared_ptr<FclWorld> world;
  test::AnalyticWorld truth;
  Aabb bounds;
  RobotBody body;
};

// A one-voxel-thick layer: at resolution 1 the lattice is a 2-D grid of nx x ny cells.
Scene layer(double nx, double ny, double radius_m) {
  Aabb b;
  b.max = Vec3(nx, ny, 1.0);
  return Scene(b, 1.0, RobotBody::sphere(radius_m));
}

Vec3 cell(double i, double j) { return Vec3(i + 0.5, j + 0.5, 0.5); }

struct Attempt {
  ob::PlannerStatus status;
  std::string reason;
  Path3 path;
  std::shared_ptr<ob::Planner> planner;
};

Attempt solve(const Scene& s, const Vec3& start, const Vec3& goal,
              const std::map<std::string, std::string>& params = {},
              const ob::GoalPtr& goal_override = nullptr,
              const ob::PlannerTerminationCondition& ptc = ob::timedPlannerTerminationCondition(60.0)) {
  auto si = makeSpaceInformation(s.bounds, s.world, s.body);
  PlanningContext context;
  context.obstacles = s.world;
  context.robot = s.body;
  context.bounds = s.bounds;
  context.start = start;
  context.goal = goal;
  context.target_trajectory = {start, goal};
  Attempt run;
  run.planner = makePlanner(catalog().find(PluginKind::Planner, "mavplan::AStar"), si, context);
  for (const auto& [name, value] : params) EXPECT_TRUE(run.planner->params().setParam(name, value)) << name;

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> a(si->getStateSpace()), b(si->getStateSpace());
  fromVec3(start, a.get());
  fromVec3(goal, b.get());
  pdef->setStartAndGoalStates(a, b);
  if (goal_override) pdef->setGoal(goal_override);
  run.planner->setProblemDefinition(pdef);
  run.planner->setup();
  run.status = run.planner->solve(ptc);
  auto* report = dynamic_cast<const PlannerReport*>(run.planner.get());
  EXPECT_NE(report, nullptr) << "AStar must implement PlannerReport";
  if (report) run.reason = report->failureReason();
  if (pdef->hasSolution())
    for (const ob::State* st : pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>()->getStates())
      run.path.push_back(toVec3(st));
  return run;
}

// Solved exactly, from the exact start to the exact goal, collision-free by the oracle.
void expectGoodPath(const Attempt& r, const Scene& s, const Vec3& start, const Vec3& goal) {
  ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION) << r.reason;
  EXPECT_EQ(r.reason, "");
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  for (std::size_t i = 1; i < r.path.size(); ++i)
    EXPECT_GT((r.path[i] - r.path[i - 1]).norm(), 1e-9) << "repeated point";
  const auto check = s.truth.checkPath(r.path, s.body);
  EXPECT_TRUE(check.free) << check.describe();
}

std::uint64_t expansions(const Attempt& r) {
  return std::stoull(r.planner->getPlannerProgressProperties().at("expansions INTEGER")());
}

}  // namespace

TEST(AStar, FreeSpaceLengthsAreTheExactLatticeDistance) {
  Aabb b;
  b.max = Vec3::Constant(10.0);
  const Scene s(b, 1.0, RobotBody::sphere(0.2));
  const Vec3 start(0.5, 0.5, 0.5);
  // (cells moved, hand-computed length): straight, 2-D diagonal, 3-D diagonal, mixed (7, 3, 1).
  const std::vector<std::pair<Vec3, double>> cases = {{Vec3(5.5, 0.5, 0.5), 5.0},
                                                      {Vec3(3.5, 3.5, 0.5), 3 * kSqrt2},
                                                      {Vec3(3.5, 3.5, 3.5), 3 * kSqrt3},
                                                      {Vec3(7.5, 3.5, 1.5), kSqrt3 + 2 * kSqrt2 + 4}};
  for (const auto& [goal, length] : cases) {
    const Attempt r = solve(s, start, goal);
    expectGoodPath(r, s, start, goal);
    EXPECT_NEAR(pathLength(r.path), length, 1e-9) << goal.transpose();
  }
  // A straight run is one segment, not one waypoint per voxel.
  EXPECT_EQ(solve(s, start, Vec3(5.5, 0.5, 0.5)).path.size(), 2u);
}

TEST(AStar, ResolutionParameterOverridesTheWorldResolution) {
  Aabb b;
  b.max = Vec3::Constant(10.0);
  const Scene s(b, 0.5, RobotBody::sphere(0.2));
  const Vec3 start(0.5, 0.5, 0.5), goal(6.5, 0.5, 0.5);
  // At the world's 0.5 m the endpoints are voxel corners, snapped to centres 0.25 m away.
  const Attempt world_res = solve(s, start, goal);
  expectGoodPath(world_res, s, start, goal);
  EXPECT_GT(world_res.path.size(), 2u);
  EXPECT_NEAR((world_res.path[1] - start).norm(), 0.25 * kSqrt3, 1e-12);
  // At 1 m both are centres: the path is the straight segment.
  const Attempt coarse = solve(s, start, goal, {{"resolution_m", "1"}});
  expectGoodPath(coarse, s, start, goal);
  EXPECT_EQ(coarse.path, (Path3{start, goal}));
}

TEST(AStar, WallForcesTheOptimalDetour) {
  // Wall over cells x = 3, y = 0..4. No corner cutting: round the wall's end through (2, 5),
  // (3, 5), (4, 5): (3 + sqrt 2) + 2 + (3 + sqrt 2). Cutting corners would give 4 + 4 sqrt 2.
  Scene s = layer(7, 7, 0.1);
  s.addBox(Vec3(3.5, 2.5, 0.5), Vec3(1, 5, 1));
  const Attempt r = solve(s, cell(1, 1), cell(5, 1));
  expectGoodPath(r, s, cell(1, 1), cell(5, 1));
  EXPECT_NEAR(pathLength(r.path), 8 + 2 * kSqrt2, 1e-9);
  EXPECT_GT(expansions(r), 0u);
}

TEST(AStar, HugeLatticeGivesTheSameDetour) {
  // 2000 x 2100 cells: above the dense-array limit (2^22 nodes), so per-node data lives in the
  // hash map of touched nodes. The extra room cannot shorten the detour.
  Scene s = layer(2000, 2100, 0.1);
  s.addBox(Vec3(3.5, 2.5, 0.5), Vec3(1, 5, 1));
  const Attempt r = solve(s, cell(1, 1), cell(5, 1));
  expectGoodPath(r, s, cell(1, 1), cell(5, 1));
  EXPECT_NEAR(pathLength(r.path), 8 + 2 * kSqrt2, 1e-9);
}

TEST(AStar, NeverCutsTheCornerBetweenBoxesTouchingAtAnEdge) {
  // Cells (3, 2) and (2, 3) blocked, touching along the edge x = y = 3; from (2, 2) to (3, 3)
  // the diagonal through that edge (sqrt 2) is forbidden, and so is every diagonal whose square
  // holds a blocked cell: the optimum is 6 straight steps round one of the boxes.
  for (const double size : {1.0, 0.4}) {  // touching unit voxels; boxes filling only the centres
    Scene s = layer(6, 6, 0.1);
    s.addBox(cell(3, 2), Vec3(size, size, 1));
    s.addBox(cell(2, 3), Vec3(size, size, 1));
    if (size < 1.0) {  // the shrunken boxes leave the diagonal itself free: only the rule forbids it
      ASSERT_TRUE(s.world->isSegmentFree(cell(2, 2), cell(3, 3), s.body));
    }
    const Attempt r = solve(s, cell(2, 2), cell(3, 3));
    expectGoodPath(r, s, cell(2, 2), cell(3, 3));
    EXPECT_NEAR(pathLength(r.path), 6.0, 1e-9) << "box size " << size;
  }
}

TEST(AStar, WallThinnerThanAVoxelIsNeverCrossed) {
  // A 2 cm plate at x = 3, y in [0, 5], between voxel centres: every node is free, but each edge
  // across it fails isSegmentFree (lazy validation). The best valid crossing is (2, 5) -> (3, 5):
  // (3 + sqrt 2) + 1 + (2 + 2 sqrt 2).
  Scene s = layer(7, 7, 0.05);
  s.addBox(Vec3(3, 2.5, 0.5), Vec3(0.02, 5, 1));
  const Attempt r = solve(s, cell(1, 1), cell(5, 1));
  expectGoodPath(r, s, cell(1, 1), cell(5, 1));
  EXPECT_NEAR(pathLength(r.path), 6 + 3 * kSqrt2, 1e-9);
  for (std::size_t i = 1; i < r.path.size(); ++i)
    EXPECT_TRUE(s.world->isSegmentFree(r.path[i - 1], r.path[i], s.body)) << "edge " << i;
}

TEST(AStar, OffCentreEndpointsAreExactAndConnected) {
  Scene s = layer(7, 7, 0.1);
  s.addBox(Vec3(3.5, 2.5, 0.5), Vec3(1, 5, 1));
  const Vec3 start(1.2, 0.7, 0.4), goal(6.3, 1.9, 0.8);
  const Attempt r = solve(s, start, goal);
  expectGoodPath(r, s, start, goal);
  EXPECT_EQ(r.path[1], cell(1, 0));  // the start's own voxel centre
  EXPECT_EQ(r.path[r.path.size() - 2], cell(6, 1));
}

TEST(AStar, OccupiedStartVoxelSnapsToAFreeNeighbour) {
  // The start's voxel centre is inside a small box; the start itself is clear of it.
  Scene s = layer(7, 7, 0.1);
  s.addBox(cell(2, 2), Vec3(0.4, 0.4, 1));
  const Vec3 start(2.1, 2.9, 0.5), goal = cell(5, 5);
  ASSERT_TRUE(s.world->isFree(start, s.body));
  ASSERT_FALSE(s.world->isFree(cell(2, 2), s.body));
  const Attempt r = solve(s, start, goal);
  expectGoodPath(r, s, start, goal);
  EXPECT_NE(r.path[1], cell(2, 2));
  EXPECT_LT((r.path[1] - start).norm(), 1.0);  // a neighbouring centre
}

TEST(AStar, StartBoxedInWithinItsVoxelFailsAsInvalidStart) {
  // A 0.6 m square of thin plates round the start: it is free, but no voxel centre (its own
  // or a neighbour's) can be reached by a free segment.
  Scene s = layer(7, 7, 0.1);
  const Vec3 start(2.1, 2.9, 0.5);
  for (const double side : {-0.3, 0.3}) {
    s.addBox(start + Vec3(side, 0, 0), Vec3(0.02, 0.62, 1));
    s.addBox(start + Vec3(0, side, 0), Vec3(0.62, 0.02, 1));
  }
  ASSERT_TRUE(s.world->isFree(start, s.body));
  const Attempt r = solve(s, start, cell(5, 5));
  EXPECT_EQ(r.status, ob::PlannerStatus::INVALID_START);
  EXPECT_TRUE(r.path.empty());
  EXPECT_CONTAINS(r.reason, "neither its voxel nor a neighbouring one is free and reachable");
}

TEST(AStar, EnclosedGoalFailsWithNoLatticePath) {
  Scene s = layer(7, 7, 0.1);
  for (int i = 3; i <= 5; ++i)
    for (int j = 3; j <= 5; ++j)
      if (i != 4 || j != 4) s.addBox(cell(i, j), Vec3(1, 1, 1));
  const Attempt r = solve(s, cell(1, 1), cell(4, 4));
  EXPECT_NE(r.status, ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_TRUE(r.path.empty());
  EXPECT_CONTAINS(r.reason, "no lattice path: the goal is not reachable at resolution 1 m");
}

TEST(AStar, ExpansionLimitAborts) {
  Scene s = layer(7, 7, 0.1);
  s.addBox(Vec3(3.5, 2.5, 0.5), Vec3(1, 5, 1));
  const Attempt r = solve(s, cell(1, 1), cell(5, 1), {{"max_expansions", "10"}});
  EXPECT_EQ(r.status, ob::PlannerStatus::ABORT);
  EXPECT_TRUE(r.path.empty());
  EXPECT_CONTAINS(r.reason, "expansion limit of 10 reached after");
  EXPECT_CONTAINS(r.reason, "raise max_expansions");
  EXPECT_EQ(expansions(r), 10u);
}

TEST(AStar, HonoursTheTerminationCondition) {
  Scene s = layer(7, 7, 0.1);
  const Attempt r =
      solve(s, cell(1, 1), cell(5, 1), {}, nullptr, ob::PlannerTerminationCondition([] { return true; }));
  EXPECT_EQ(r.status, ob::PlannerStatus::TIMEOUT);
  EXPECT_TRUE(r.path.empty());
  EXPECT_CONTAINS(r.reason, "without reaching the goal");
}

TEST(AStar, RejectsGoalsThatAreNotAState) {
  struct Ball : ob::GoalRegion {
    explicit Ball(const ob::SpaceInformationPtr& si) : ob::GoalRegion(si) {}
    double distanceGoal(const ob::State* st) const override { return (toVec3(st) - cell(5, 1)).norm(); }
  };
  Scene s = layer(7, 7, 0.1);
  const Attempt r = solve(s, cell(1, 1), cell(5, 1), {},
                          std::make_shared<Ball>(makeSpaceInformation(s.bounds, s.world, s.body)));
  EXPECT_EQ(r.status, ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE);
  EXPECT_CONTAINS(r.reason, "GoalState");
}

TEST(AStar, PlannerDataHoldsThePath) {
  Scene s = layer(7, 7, 0.1);
  s.addBox(Vec3(3.5, 2.5, 0.5), Vec3(1, 5, 1));
  const Attempt r = solve(s, cell(1, 1), cell(5, 1));
  ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION);
  ob::PlannerData data(r.planner->getSpaceInformation());
  r.planner->getPlannerData(data);
  EXPECT_EQ(data.numVertices(), r.path.size());
  EXPECT_EQ(data.numEdges(), r.path.size() - 1);
  EXPECT_EQ(data.numStartVertices(), 1u);
  EXPECT_EQ(data.numGoalVertices(), 1u);
}

// An eager Dijkstra over the same graph (voxel centres free by isFree, 26 moves whose bounding
// cube is free and whose segment passes isSegmentFree): the lattice optimum A* must match.
double latticeOptimum(const Scene& s, const std::array<int, 3>& n, const std::array<int, 3>& from,
                      const std::array<int, 3>& to) {
  auto centre = [](const std::array<int, 3>& c) { return Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5); };
  auto inside = [&](const std::array<int, 3>& c) {
    for (int a = 0; a < 3; ++a)
      if (c[a] < 0 || c[a] >= n[a]) return false;
    return true;
  };
  auto free = [&](const std::array<int, 3>& c) { return inside(c) && s.world->isFree(centre(c), s.body); };
  std::map<std::array<int, 3>, double> dist{{from, 0.0}};
  using Item = std::pair<double, std::array<int, 3>>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  open.push({0.0, from});
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (u == to) return d;
    if (d > dist[u]) continue;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::array<int, 3> v{u[0] + dx, u[1] + dy, u[2] + dz};
          if (v == u) continue;
          bool cube_free = true;
          for (int cx : {0, dx})
            for (int cy : {0, dy})
              for (int cz : {0, dz}) cube_free = cube_free && free({u[0] + cx, u[1] + cy, u[2] + cz});
          if (!cube_free || !s.world->isSegmentFree(centre(u), centre(v), s.body)) continue;
          const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          if (auto it = dist.find(v); it == dist.end() || nd < it->second) dist[v] = nd, open.push({nd, v});
        }
  }
  return std::numeric_limits<double>::infinity();
}

TEST(AStar, MatchesAnEagerDijkstraOnRandomWorldsWithThinObstacles) {
  // Thin plates between voxel centres make many edges invalid between free nodes, which is
  // where lazy edge validation and re-parenting must still give the optimum.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::array<int, 3> n{8, 8, 3};
  int solved = 0, unreachable = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Aabb b;
    b.max = Vec3(n[0], n[1], n[2]);
    // Every third world with a box body (its swept check is conservative, not exact).
    const RobotBody body =
        trial % 3 == 2
            ? RobotBody::box(Vec3(0.1 + 0.5 * unit(rng), 0.1 + 0.5 * unit(rng), 0.1 + 0.5 * unit(rng)))
            : RobotBody::sphere(0.05 + 0.25 * unit(rng));
    Scene s(b, 1.0, body);
    for (int k = 0; k < 8; ++k) {
      Vec3 size(0.02 + 2.5 * unit(rng), 0.02 + 2.5 * unit(rng), 0.02 + 3 * unit(rng));
      size[k % 2] = 0.02 + 0.1 * unit(rng);  // a plate, alternately across x and y
      s.addBox(Vec3(8 * unit(rng), 8 * unit(rng), 3 * unit(rng)), size);
    }
    auto randomFreeCell = [&] {
      for (;;) {
        const std::array<int, 3> c{int(rng() % n[0]), int(rng() % n[1]), int(rng() % n[2])};
        if (s.world->isFree(Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5), s.body)) return c;
      }
    };
    const std::array<int, 3> from = randomFreeCell(), to = randomFreeCell();
    if (from == to) continue;
    const Vec3 start(from[0] + 0.5, from[1] + 0.5, from[2] + 0.5),
        goal(to[0] + 0.5, to[1] + 0.5, to[2] + 0.5);
    const double optimum = latticeOptimum(s, n, from, to);
    const Attempt r = solve(s, start, goal);
    if (std::isinf(optimum)) {
      ++unreachable;
      EXPECT_NE(r.status, ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial;
      EXPECT_CONTAINS(r.reason, "no lattice path");
    } else {
      ++solved;
      expectGoodPath(r, s, start, goal);
      EXPECT_NEAR(pathLength(r.path), optimum, 1e-9) << "trial " << trial;
    }
  }
  EXPECT_GT(solved, 100);
}

TEST(AStar, ReparentedNodeIsPushedAgainNotClosed) {
  // Found by the random test above (then shrunk): two thin plates where a node loses its first
  // parent edge. Closing it at once with its best closed neighbour (as Lazy Theta* does) gives
  // 2 - sqrt 2 more than the optimum sqrt 3 + 2 sqrt 2 + 1, which arrives through a neighbour
  // still open at that moment.
  Aabb b;
  b.max = Vec3(8, 8, 3);
  Scene s(b, 1.0, RobotBody::sphere(0.13));
  s.addBox(Vec3(2.9, 1.41, 1.89), Vec3(0.1, 1.96, 0.82));
  s.addBox(Vec3(3.74, 1.54, 1.27), Vec3(0.06, 1.82, 3.0));
  const Vec3 start(6.5, 3.5, 0.5), goal(2.5, 1.5, 2.5);
  const Attempt r = solve(s, start, goal);
  expectGoodPath(r, s, start, goal);
  EXPECT_NEAR(latticeOptimum(s, {8, 8, 3}, {6, 3, 0}, {2, 1, 2}), kSqrt3 + 2 * kSqrt2 + 1, 1e-9);
  EXPECT_NEAR(pathLength(r.path), kSqrt3 + 2 * kSqrt2 + 1, 1e-9);
}

// Voxel worlds: the planner reads the grid collider's bitmaps (BodyOccupancyGrid) instead of
// calling isFree per cell and skips the swept check of moves inside clear voxels. Its lengths
// must equal the eager Dijkstra's over isFree / isSegmentFree, and equal A*'s on the same
// voxels checked by FCL (no grid view), for boxes with whole-voxel half extents (no band) and
// for spheres and odd boxes (a band of cells only isFree can answer).
TEST(AStar, GridViewOnVoxelWorldsGivesTheSameOptimum) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double res = 0.25;
  const std::array<int, 3> n{12, 12, 4};
  int solved = 0, viewed = 0;
  for (int trial = 0; trial < 60; ++trial) {
    auto tree = std::make_shared<octomap::OcTree>(res);
    for (int k = 0; k < 40; ++k) {  // vertical runs of voxels, some a column, some a stub
      const double x = (int(rng() % n[0]) + 0.5) * res, y = (int(rng() % n[1]) + 0.5) * res;
      const int top = 1 + int(rng() % n[2]);
      for (int z = 0; z < top; ++z) tree->updateNode(octomap::point3d(x, y, (z + 0.5) * res), true);
    }
    tree->updateInnerOccupancy();
    const RobotBody body =
        trial % 3 == 0 ? RobotBody::box(Vec3(2 * res, 2 * res, 2 * res))  // no band
        : trial % 3 == 1
            ? RobotBody::sphere(0.05 + 0.2 * unit(rng))
            : RobotBody::box(Vec3(0.1 + 0.4 * unit(rng), 0.1 + 0.4 * unit(rng), 0.1 + 0.3 * unit(rng)));
    Aabb b;
    b.max = Vec3(n[0] * res, n[1] * res, n[2] * res);
    Scene grid(b, res, body), fcl(b, res, body);
    grid.world->addOctree(tree);
    fcl.world->addOctree(tree);
    fcl.world->setVoxelCollision(VoxelCollision::Fcl);
    ASSERT_TRUE(grid.world->occupancyGrid(body).has_value()) << "trial " << trial;
    ASSERT_FALSE(fcl.world->occupancyGrid(body).has_value()) << "trial " << trial;
    ++viewed;
    auto centre = [&](const std::array<int, 3>& c) -> Vec3 {
      return Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5) * res;
    };
    auto randomFreeCell = [&]() -> std::optional<std::array<int, 3>> {
      for (int attempt = 0; attempt < 1000; ++attempt) {
        const std::array<int, 3> c{int(rng() % n[0]), int(rng() % n[1]), int(rng() % n[2])};
        if (grid.world->isFree(centre(c), body)) return c;
      }
      return std::nullopt;
    };
    const auto from = randomFreeCell(), to = randomFreeCell();
    if (!from || !to || *from == *to) continue;
    // The eager Dijkstra works in cells: the grid world's queries, scaled by the resolution.
    struct Scaled : ObstacleQuery {
      const ObstacleQuery& w;
      double r;
      Scaled(const ObstacleQuery& world, double res_m) : w(world), r(res_m) {}
      bool isFree(const Vec3& p, const RobotBody& bd) const override { return w.isFree(p * r, bd); }
      bool isSegmentFree(const Vec3& a, const Vec3& c, const RobotBody& bd) const override {
        return w.isSegmentFree(a * r, c * r, bd);
      }
      double clearance(const Vec3& p, const RobotBody& bd) const override { return w.clearance(p * r, bd); }
      std::optional<NearestObstacle> nearestObstacle(const Vec3& p) const override {
        return w.nearestObstacle(p * r);
      }
      std::vector<Vec3> obstaclesWithin(const Vec3& c, double rad) const override {
        return w.obstaclesWithin(c * r, rad * r);
      }
      double resolution_m() const override { return 1.0; }
    };
    const double optimum = [&] {
      const Scaled scaled(*grid.world, res);
      auto inside = [&](const std::array<int, 3>& c) {
        for (int a = 0; a < 3; ++a)
          if (c[a] < 0 || c[a] >= n[a]) return false;
        return true;
      };
      auto mid = [](const std::array<int, 3>& c) -> Vec3 { return Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5); };
      auto free = [&](const std::array<int, 3>& c) { return inside(c) && scaled.isFree(mid(c), body); };
      std::map<std::array<int, 3>, double> dist{{*from, 0.0}};
      using Item = std::pair<double, std::array<int, 3>>;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
      open.push({0.0, *from});
      while (!open.empty()) {
        const auto [d, u] = open.top();
        open.pop();
        if (u == *to) return d * res;
        if (d > dist[u]) continue;
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const std::array<int, 3> v{u[0] + dx, u[1] + dy, u[2] + dz};
              if (v == u) continue;
              bool cube_free = true;
              for (int cx : {0, dx})
                for (int cy : {0, dy})
                  for (int cz : {0, dz}) cube_free = cube_free && free({u[0] + cx, u[1] + cy, u[2] + cz});
              if (!cube_free || !scaled.isSegmentFree(mid(u), mid(v), body)) continue;
              const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
              if (auto it = dist.find(v); it == dist.end() || nd < it->second)
                dist[v] = nd, open.push({nd, v});
            }
      }
      return std::numeric_limits<double>::infinity();
    }();
    const Vec3 start = centre(*from), goal = centre(*to);
    const Attempt on_grid = solve(grid, start, goal), on_fcl = solve(fcl, start, goal);
    if (std::isinf(optimum)) {
      EXPECT_NE(on_grid.status, ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial;
      EXPECT_NE(on_fcl.status, ob::PlannerStatus::EXACT_SOLUTION) << "trial " << trial;
      continue;
    }
    ++solved;
    ASSERT_EQ(on_grid.status, ob::PlannerStatus::EXACT_SOLUTION)
        << "trial " << trial << ": " << on_grid.reason;
    EXPECT_NEAR(pathLength(on_grid.path), optimum, 1e-7) << "trial " << trial;
    // Every edge of the grid-view path is free by FCL on the same voxels.
    for (std::size_t i = 1; i < on_grid.path.size(); ++i)
      EXPECT_TRUE(fcl.world->isSegmentFree(on_grid.path[i - 1], on_grid.path[i], body)) << "trial " << trial;
    // FCL is conservative for boxes (its sweep is covered by boxes): never shorter than the grid's.
    if (on_fcl.status == ob::PlannerStatus::EXACT_SOLUTION) {
      EXPECT_GE(pathLength(on_fcl.path), optimum - 1e-7) << "trial " << trial;
      if (body.shape == RobotBody::Shape::Sphere) {
        EXPECT_NEAR(pathLength(on_fcl.path), optimum, 1e-7) << "trial " << trial;
      }
    }
  }
  EXPECT_EQ(viewed, 60);
  EXPECT_GT(solved, 35);
}

// End to end through a registry file and plan(), on every example problem.
TEST(AStar, PlansEveryExampleProblemThroughTheRegistry) {
  const std::string registry_file =
      writeTestFile("astar_planners.yaml", "planners:\n  astar: {type: mavplan::AStar}\n");
  const PlannerRegistry registry = PlannerRegistry::fromFile(registry_file);
  PlanRequest request;
  request.planner_id = "astar";
  request.time_limit_s = 60.0;
  for (const char* name :
       {"boxes.yaml", "forest.yaml", "wall_box_robot.yaml", "octomap.yaml", "point_cloud.yaml"}) {
    const std::string file = sourceConfig(std::string("problems/") + name);
    const PlanningProblem problem = loadProblem(file);
    const PlanResult r = plan(registry, problem, request);
    ASSERT_TRUE(r.solved) << name << ": " << r.status << ": " << r.message;
    EXPECT_EQ(r.waypoints.front(), problem.start) << name;
    EXPECT_EQ(r.waypoints.back(), problem.goal) << name;
    EXPECT_GE(r.length_m, (problem.goal - problem.start).norm()) << name;
    const auto check = test::AnalyticWorld::fromProblemFile(file).checkPath(r.waypoints, problem.robot);
    EXPECT_TRUE(check.free) << name << ": " << check.describe();
  }

  // A goal inside a closed shell: plan() reports the planner's reason.
  const std::string shell = writeTestFile("astar_shell.yaml", mavplan::test::enclosedGoalProblem(0.5));
  const PlanResult unreachable = plan(registry, loadProblem(shell), request);
  EXPECT_FALSE(unreachable.solved);
  EXPECT_TRUE(unreachable.waypoints.empty());
  EXPECT_CONTAINS(unreachable.message, "no lattice path");
}
