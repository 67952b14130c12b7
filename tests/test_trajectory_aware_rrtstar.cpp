// mavplan::TrajectoryAwareRRTstar (the paper's Algorithm 2 inside OMPL's RRT*):
//  - its sampler on its own (compiled into this test): samples far from obstacles pass through
//    untouched; every refined sample is in bounds, free, farther than fail_safe_distance_m from
//    every obstacle (so also from the point that triggered it) and inside the last candidate
//    ball; when no candidate qualifies the original sample is kept;
//  - the planner through a registry file: parameters applied, bad ones rejected, the "refined
//    samples" progress property (reset by clear()), collision-free paths by the analytic oracle,
//    tree vertices and solution waypoints kept beyond fail_safe of obstacles far more often than
//    plain RRT*'s, refine_time_s improving the solution, composition with the ellipsoid sampler.
#include <mavplan/ompl_collision.hpp>
#include <mavplan/path_metrics.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/base/Planner.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <random>

#include "analytic_world.hpp"
#include "scene.hpp"
#include "test_helpers.hpp"
#include "trajectory_aware_sampler.hpp"

using namespace mavplan;
namespace ob = ompl::base;
using mavplan::test::AnalyticWorld;
using mavplan::test::messageOf;
using mavplan::test::Scene;
using mavplan::test::writeTestFile;

namespace {

// Obstacles on and beside the straight line (1, 5, 5) -> (9, 5, 5), with wide free space around.
Scene lineScene() {
  Scene s;
  s.addBox(Vec3(3, 5, 5), Vec3(0.4, 2.0, 2.0));
  s.addSphere(Vec3(5, 5.6, 5.3), 0.8);
  s.addBox(Vec3(7, 4.4, 4.6), Vec3(0.4, 1.6, 1.6));
  return s;
}
const Vec3 kStart(1, 5, 5), kGoal(9, 5, 5);

// A closed box shell around kGoal: a planner runs until its termination condition.
void sealGoal(Scene& scene) {
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      Vec3 c = kGoal, size = Vec3::Constant(1.4);
      c[axis] += side * 0.6;
      size[axis] = 0.2;
      scene.addBox(c, size);
    }
}

// An inner sampler replaying (and recording) uniform draws of its own.
class RecordingSampler : public ob::StateSampler {
 public:
  explicit RecordingSampler(const ob::StateSpace* space)
      : StateSampler(space), uniform_(space->allocDefaultStateSampler()) {}
  void sampleUniform(ob::State* state) override {
    uniform_->sampleUniform(state);
    drawn.push_back(toVec3(state));
  }
  void sampleUniformNear(ob::State* s, const ob::State* n, double d) override {
    uniform_->sampleUniformNear(s, n, d);
  }
  void sampleGaussian(ob::State* s, const ob::State* m, double d) override {
    uniform_->sampleGaussian(s, m, d);
  }
  std::deque<Vec3> drawn;

 private:
  ob::StateSamplerPtr uniform_;
};

std::shared_ptr<ob::RealVectorStateSpace> space10() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  space->setBounds(0.0, 10.0);
  return space;
}

// ---- The planner through a registry, solved by hand so the planner object stays reachable.

const std::string& registryFile() {
  static const std::string file = writeTestFile(
      "trajectory_aware_planners.yaml",
      "samplers:\n"
      "  ellipse:\n"
      "    type: mavplan::EllipsoidSampler\n"
      "    params: {conjugate_diameter_m: 6.0, fallback_probability: 0.0, vehicle_sphere_probability: 0.0}\n"
      "planners:\n"
      "  tarrt: {type: mavplan::TrajectoryAwareRRTstar}\n"
      "  tarrt_tuned:\n"
      "    type: mavplan::TrajectoryAwareRRTstar\n"
      "    params: {trigger_distance_m: 1.5, ball_radius_m: 2.5, points_per_attempt: 17, attempts: 3,\n"
      "             fail_safe_distance_m: 0.5, refine_time_s: 0.25, range: 1.5}\n"
      "  tarrt_refine:\n"
      "    type: mavplan::TrajectoryAwareRRTstar\n"
      "    termination: time_limit\n"
      "    params: {refine_time_s: 0.3}\n"
      "  tarrt_ellipse: {type: mavplan::TrajectoryAwareRRTstar, sampler: ellipse}\n"
      "  rrtstar: {type: ompl::geometric::RRTstar}\n"
      "  tarrt_long: {type: mavplan::TrajectoryAwareRRTstar, params: {range: 20}}\n"
      "  rrtstar_long: {type: ompl::geometric::RRTstar, params: {range: 20}}\n"
      "  tarc: {type: mavplan::TrajectoryAwareRRTConnect}\n"
      "  tarc_tuned:\n"
      "    type: mavplan::TrajectoryAwareRRTConnect\n"
      "    sampler: ellipse\n"
      "    params: {trigger_distance_m: 1.5, ball_radius_m: 2.5, points_per_attempt: 17, attempts: 3,\n"
      "             fail_safe_distance_m: 0.5, range: 1.5}\n");
  return file;
}

const PlannerRegistry& registry() {
  static const PlannerRegistry r = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    return PlannerRegistry::fromFile(registryFile());
  }();
  return r;
}

struct Solved {
  ConfiguredPlanner configured;
  ob::ProblemDefinitionPtr pdef;
  ob::PlannerStatus status;
  Path3 path;
  std::uint64_t refined = 0;
  std::vector<double> improving_costs;  // from the intermediate-solution callback
};

std::uint64_t refinedProperty(const ob::Planner& planner) {
  const auto& props = planner.getPlannerProgressProperties();
  const auto it = props.find("refined samples INTEGER");
  if (it == props.end()) {
    ADD_FAILURE() << "no 'refined samples INTEGER' progress property on " << planner.getName();
    return 0;
  }
  return std::stoull(it->second());
}

// What plan() does, with the planner kept. `ptc` defaults to plan()'s first-solution condition.
Solved solve(const std::string& id, const Scene& scene, const Vec3& start, const Vec3& goal,
             const RobotBody& body, std::optional<ob::PlannerTerminationCondition> ptc = std::nullopt,
             double time_limit_s = 10.0) {
  Solved out;
  auto si = makeSpaceInformation(scene.bounds, scene.world, body);
  PlanningContext context;
  context.obstacles = scene.world;
  context.robot = body;
  context.bounds = scene.bounds;
  context.start = start;
  context.goal = goal;
  context.target_trajectory = {start, goal};
  out.configured = registry().makePlanner(id, si, context);
  out.pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> s(si->getStateSpace()), g(si->getStateSpace());
  fromVec3(start, s.get());
  fromVec3(goal, g.get());
  out.pdef->setStartAndGoalStates(s, g);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  const bool first_solution = registry().planner(id).termination == Termination::FirstSolution;
  if (first_solution) objective->setCostThreshold(objective->infiniteCost());
  out.pdef->setOptimizationObjective(objective);
  auto* costs = &out.improving_costs;
  out.pdef->setIntermediateSolutionCallback([costs](const ob::Planner*, const std::vector<const ob::State*>&,
                                                    const ob::Cost cost) { costs->push_back(cost.value()); });
  ob::Planner& planner = *out.configured.planner;
  planner.setProblemDefinition(out.pdef);
  planner.setup();
  if (!ptc) {
    ptc = ob::timedPlannerTerminationCondition(time_limit_s);
    if (first_solution)
      ptc = ob::plannerOrTerminationCondition(*ptc, ob::exactSolnPlannerTerminationCondition(out.pdef));
  }
  out.status = planner.solve(*ptc);
  if (out.pdef->hasSolution())
    for (const ob::State* st : out.pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>()->getStates())
      out.path.push_back(toVec3(st));
  if (std::string(planner.getName()).rfind("TrajectoryAware", 0) == 0) out.refined = refinedProperty(planner);
  return out;
}

std::vector<Vec3> treeVertices(const ob::Planner& planner) {
  ob::PlannerData data(planner.getSpaceInformation());
  planner.getPlannerData(data);
  std::vector<Vec3> out;
  for (unsigned i = 0; i < data.numVertices(); ++i)
    if (!data.isStartVertex(i) && !data.isGoalVertex(i)) out.push_back(toVec3(data.getVertex(i).getState()));
  return out;
}

PlanResult planWith(const std::string& id, const std::string& problem_file, double time_limit_s = 10.0) {
  PlanRequest request;
  request.planner_id = id;
  request.time_limit_s = time_limit_s;
  return plan(registry(), loadProblem(problem_file), request);
}

}  // namespace

// ============================== the sampler on its own ==============================

TEST(TrajectoryAwareSampler, RefinedSamplesAreFreeInBoundsAndFartherThanFailSafeFromEveryObstacle) {
  Scene scene = lineScene();
  // Clutter beside the line, so a candidate far from the triggering obstacle can still be near
  // another one.
  for (double x : {2.0, 4.0, 6.0, 8.0})
    for (double y : {3.5, 6.5}) scene.addBox(Vec3(x, y, 5), Vec3(0.5, 0.5, 10));
  const RobotBody body = RobotBody::sphere(0.2);
  auto space = space10();
  TrajectoryAwareSettings settings;
  settings.fail_safe_distance_m = 0.5;
  auto inner = std::make_shared<RecordingSampler>(space.get());
  const Path3 trajectory = {kStart, kGoal};
  TrajectoryAwareSampler sampler(space.get(), inner, scene.world, body, trajectory, scene.bounds, settings);
  ob::ScopedState<> state(space);
  const double max_radius = settings.ball_radius_m * std::pow(2.0, settings.attempts);
  std::uint64_t refined = 0, unchanged_near = 0;
  for (int i = 0; i < 20000; ++i) {
    sampler.sampleUniform(state.get());
    ASSERT_EQ(inner->drawn.size(), 1u) << "one inner draw per sample";
    const Vec3 original = inner->drawn.front();
    inner->drawn.clear();
    const Vec3 got = toVec3(state.get());
    const auto nearest = scene.world->nearestObstacle(original);
    ASSERT_TRUE(nearest);
    if (nearest->distance_m > settings.trigger_distance_m) {
      EXPECT_EQ(got, original) << "samples far from obstacles pass through";
      continue;
    }
    if (got == original) {  // no candidate found (or, vanishingly rarely, drawn again)
      ++unchanged_near;
      continue;
    }
    ++refined;
    EXPECT_TRUE(scene.bounds.contains(got)) << got.transpose();
    EXPECT_TRUE(scene.world->isFree(got, body)) << got.transpose();
    EXPECT_GT(scene.truth.clearance(got, body), 0.0) << "the oracle agrees: " << got.transpose();
    EXPECT_GT((got - nearest->point).norm(), settings.fail_safe_distance_m)
        << "refined sample " << got.transpose() << " too close to the obstacle point "
        << nearest->point.transpose() << " that triggered it (the paper's condition)";
    EXPECT_GT(scene.truth.pointDistance(got), settings.fail_safe_distance_m)
        << "refined sample " << got.transpose() << " within fail_safe of some obstacle";
    const Vec3 center = closestPointOnPath(trajectory, nearest->point);
    EXPECT_LE((got - center).norm(), max_radius + 1e-9) << "outside the largest candidate ball";
  }
  EXPECT_EQ(sampler.refinedSamples(), refined);
  EXPECT_GT(refined, 1000u);  // the obstacles fill a good share of the 1 m trigger shell
  EXPECT_LT(unchanged_near, refined / 10) << "with wide free space a candidate is nearly always found";
}

TEST(TrajectoryAwareSampler, KeepsTheOriginalSampleWhenNoCandidateQualifies) {
  const Scene scene = lineScene();
  auto space = space10();
  TrajectoryAwareSettings settings;
  settings.fail_safe_distance_m = 100.0;  // farther than anything in the 10 m world
  auto counter = std::make_shared<std::atomic<std::uint64_t>>(0);
  auto inner = std::make_shared<RecordingSampler>(space.get());
  TrajectoryAwareSampler sampler(space.get(), inner, scene.world, RobotBody::sphere(0.2), {kStart, kGoal},
                                 scene.bounds, settings, counter);
  ob::ScopedState<> state(space);
  for (int i = 0; i < 2000; ++i) {
    sampler.sampleUniform(state.get());
    EXPECT_EQ(toVec3(state.get()), inner->drawn.back());
  }
  EXPECT_EQ(sampler.refinedSamples(), 0u);
  EXPECT_EQ(counter->load(), 0u);
}

TEST(TrajectoryAwareSampler, PassesEverythingThroughInAnEmptyWorldOrWithoutATrajectory) {
  auto space = space10();
  Aabb bounds;
  bounds.max = Vec3::Constant(10);
  const auto empty = std::make_shared<FclWorld>();
  const Scene scene = lineScene();
  for (int variant = 0; variant < 2; ++variant) {
    auto inner = std::make_shared<RecordingSampler>(space.get());
    TrajectoryAwareSampler sampler(space.get(), inner, variant == 0 ? empty : scene.world,
                                   RobotBody::sphere(0.2), variant == 0 ? Path3{kStart, kGoal} : Path3{},
                                   bounds, TrajectoryAwareSettings{});
    ob::ScopedState<> state(space);
    for (int i = 0; i < 1000; ++i) {
      sampler.sampleUniform(state.get());
      EXPECT_EQ(toVec3(state.get()), inner->drawn.back());
    }
    EXPECT_EQ(sampler.refinedSamples(), 0u);
  }
}

// ============================== the planner through the registry ==============================

TEST(TrajectoryAwareRRTstar, ConfiguredParametersAreApplied) {
  const Scene scene = lineScene();
  auto si = makeSpaceInformation(scene.bounds, scene.world, RobotBody::sphere(0.2));
  PlanningContext context;
  ConfiguredPlanner tuned = registry().makePlanner("tarrt_tuned", si, context);
  EXPECT_EQ(tuned.planner->getName(), "TrajectoryAwareRRTstar");
  const std::map<std::string, double> expected = {{"trigger_distance_m", 1.5},
                                                  {"ball_radius_m", 2.5},
                                                  {"points_per_attempt", 17},
                                                  {"attempts", 3},
                                                  {"fail_safe_distance_m", 0.5},
                                                  {"refine_time_s", 0.25},
                                                  {"range", 1.5}};
  for (const auto& [name, value] : expected) {
    std::string text;
    ASSERT_TRUE(tuned.planner->params().getParam(name, text)) << name;
    EXPECT_DOUBLE_EQ(std::stod(text), value) << name;
  }
  // The defaults (TrajectoryAwareSettings) on the untuned instance.
  ConfiguredPlanner plain = registry().makePlanner("tarrt", si, context);
  const TrajectoryAwareSettings defaults;
  const std::map<std::string, double> default_values = {
      {"trigger_distance_m", defaults.trigger_distance_m},     {"ball_radius_m", defaults.ball_radius_m},
      {"points_per_attempt", defaults.points_per_attempt},     {"attempts", defaults.attempts},
      {"fail_safe_distance_m", defaults.fail_safe_distance_m}, {"refine_time_s", 0.0}};
  for (const auto& [name, value] : default_values) {
    std::string text;
    ASSERT_TRUE(plain.planner->params().getParam(name, text)) << name;
    EXPECT_DOUBLE_EQ(std::stod(text), value) << name;
  }
  EXPECT_EQ(refinedProperty(*plain.planner), 0u) << "nothing refined before solving";
}

TEST(TrajectoryAwareRRTstar, UnknownOrOutOfRangeParametersAreRegistryErrors) {
  std::string msg = messageOf<ConfigError>([] {
    PlannerRegistry::fromFile(
        writeTestFile("tarrt_bad_param.yaml",
                      "planners:\n"
                      "  tarrt: {type: mavplan::TrajectoryAwareRRTstar, params: {fail_safe: 0.5}}\n"));
  });
  EXPECT_CONTAINS(msg, "tarrt_bad_param.yaml:2");
  EXPECT_CONTAINS(msg, "unknown parameter 'fail_safe'");
  EXPECT_CONTAINS(msg, "fail_safe_distance_m");  // the valid names are listed
  EXPECT_CONTAINS(msg, "trigger_distance_m");
  msg = messageOf<ConfigError>([] {
    PlannerRegistry::fromFile(writeTestFile(
        "tarrt_bad_value.yaml",
        "planners:\n"
        "  tarrt: {type: mavplan::TrajectoryAwareRRTstar, params: {fail_safe_distance_m: -1}}\n"));
  });
  EXPECT_CONTAINS(msg, "fail_safe_distance_m: value -1 out of range");
  msg = messageOf<ConfigError>([] {
    PlannerRegistry::fromFile(
        writeTestFile("tarrt_bad_count.yaml",
                      "planners:\n"
                      "  tarrt: {type: mavplan::TrajectoryAwareRRTstar, params: {points_per_attempt: 0}}\n"));
  });
  EXPECT_CONTAINS(msg, "points_per_attempt: value 0 out of range");
}

TEST(TrajectoryAwareRRTstar, PathsThroughObstaclesNearTheLineAreCollisionFree) {
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> jitter(-0.6, 0.6);
  std::uint64_t refined = 0;  // a quick first solution may need no refinement at all
  for (int w = 0; w < 6; ++w) {
    std::ostringstream yaml;
    yaml << "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n  obstacles:\n";
    for (double x : {2.5, 4.0, 5.5, 7.0})
      yaml << "    - {type: box, center: [" << x << ", " << 5 + jitter(gen) << ", " << 5 + jitter(gen)
           << "], size: [0.3, " << 1.5 + jitter(gen) << ", " << 1.5 + jitter(gen) << "]}\n";
    yaml << "    - {type: sphere, center: [" << 6.2 + jitter(gen) << ", " << 5 + jitter(gen)
         << ", 5], radius: 0.5}\n"
         << "    - {type: cylinder, center: [" << 3.2 + jitter(gen) << ", 5, 5], radius: 0.3, height: 10}\n"
         << "robot: {shape: sphere, radius_m: 0.25}\nstart: [1, 5, 5]\ngoal: [9, 5, 5]\n";
    const std::string file = writeTestFile("tarrt_line_" + std::to_string(w) + ".yaml", yaml.str());
    const AnalyticWorld truth = AnalyticWorld::fromProblemFile(file);
    const PlanningProblem problem = loadProblem(file);
    for (const char* id : {"tarrt", "tarrt_tuned", "tarrt_ellipse"}) {
      const PlanResult r = planWith(id, file);
      ASSERT_TRUE(r.solved) << id << " on world " << w << ": " << r.status;
      EXPECT_EQ(r.waypoints.front(), problem.start);
      EXPECT_LT((r.waypoints.back() - problem.goal).norm(), 1e-9);
      auto check = truth.checkPath(r.waypoints, problem.robot);
      EXPECT_TRUE(check.free) << id << " on world " << w << ": " << check.describe();
      check = truth.checkPath(r.smoothed_waypoints, problem.robot);
      EXPECT_TRUE(check.free) << id << " on world " << w << " smoothed (" << r.metrics.smoothing
                              << "): " << check.describe();
      if (std::string(id) == "tarrt_ellipse") {
        EXPECT_EQ(r.sampler_id, "ellipse");
        EXPECT_GT(r.sampler_samples, 0u) << "the refining sampler wraps the configured one";
      }
    }
    // The refinement happens on these worlds.
    const Scene scene = [&] {
      Scene s;
      s.world = problem.world.obstacles;
      return s;
    }();
    refined += solve("tarrt", scene, problem.start, problem.goal, problem.robot).refined;
  }
  EXPECT_GT(refined, 0u);
}

// The bidirectional variant: the same refinement, RRT-Connect's trees.
TEST(TrajectoryAwareRRTConnect, ConfiguredParametersAreApplied) {
  const Scene scene = lineScene();
  auto si = makeSpaceInformation(scene.bounds, scene.world, RobotBody::sphere(0.2));
  PlanningContext context;
  ConfiguredPlanner tuned = registry().makePlanner("tarc_tuned", si, context);
  EXPECT_EQ(tuned.planner->getName(), "TrajectoryAwareRRTConnect");
  const std::map<std::string, double> expected = {{"trigger_distance_m", 1.5},   {"ball_radius_m", 2.5},
                                                  {"points_per_attempt", 17},    {"attempts", 3},
                                                  {"fail_safe_distance_m", 0.5}, {"range", 1.5}};
  for (const auto& [name, value] : expected) {
    std::string text;
    ASSERT_TRUE(tuned.planner->params().getParam(name, text)) << name;
    EXPECT_DOUBLE_EQ(std::stod(text), value) << name;
  }
  std::string text;
  EXPECT_FALSE(tuned.planner->params().getParam("refine_time_s", text))
      << "RRT-Connect has nothing to refine";
  EXPECT_EQ(refinedProperty(*tuned.planner), 0u);
}

TEST(TrajectoryAwareRRTConnect, RefinesSamplesAndFindsCollisionFreePaths) {
  std::uint64_t refined = 0;
  const Scene scene = [] {
    Scene s = lineScene();
    for (double x : {2.5, 4.0, 5.5, 7.0}) s.addBox(Vec3(x, 5, 5), Vec3(0.3, 2.0, 2.0));
    return s;
  }();
  for (const char* id : {"tarc", "tarc_tuned"})
    for (int run = 0; run < 5; ++run) {
      const Solved r = solve(id, scene, kStart, kGoal, RobotBody::sphere(0.25));
      ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION) << id;
      EXPECT_EQ(r.path.front(), kStart);
      EXPECT_LT((r.path.back() - kGoal).norm(), 1e-9);
      const auto check = scene.truth.checkPath(r.path, RobotBody::sphere(0.25));
      EXPECT_TRUE(check.free) << id << ": " << check.describe();
      refined += r.refined;
    }
  EXPECT_GT(refined, 0u) << "samples near the plates are refined";
  Scene empty;
  EXPECT_EQ(solve("tarc", empty, kStart, kGoal, RobotBody::sphere(0.2)).refined, 0u);
}

TEST(TrajectoryAwareRRTstar, NothingIsRefinedInAnEmptyWorld) {
  Scene empty;
  const Solved s = solve("tarrt", empty, kStart, kGoal, RobotBody::sphere(0.2));
  EXPECT_EQ(s.status, ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(s.refined, 0u);
}

// The clearance the refinement buys, over the whole tree: with the goal sealed off, both
// planners run the same number of iterations over the same cluttered world (1 m corridors), and
// the share of tree vertices closer than fail_safe_distance_m (0.5) to an obstacle (by the
// oracle) is compared. Plain RRT*'s vertices fall there in proportion to volume; the
// trajectory-aware planner moves every sample within trigger_distance_m of an obstacle to a
// free point beyond fail_safe of every obstacle. With a range longer than the world every
// vertex is a sample, so only a sample no candidate could replace (vanishingly rare here) may
// be near; with the default range, steps towards refined samples may end nearer.
TEST(TrajectoryAwareRRTstar, TreeVerticesKeepTheFailSafeDistanceFarMoreOftenThanPlainRRTstar) {
  Scene scene = lineScene();
  // A forest of posts with wide (> 1 m) corridors between them.
  for (double x : {2.0, 4.0, 6.0, 8.0})
    for (double y : {1.5, 3.5, 6.5, 8.5}) scene.addBox(Vec3(x, y, 5), Vec3(0.5, 0.5, 10));
  // Unreachable, so neither planner stops early.
  const Vec3 goal = kGoal;
  sealGoal(scene);
  const RobotBody body = RobotBody::sphere(0.2);
  const double fail_safe = 0.5;
  auto nearShare = [&](const std::vector<Vec3>& vertices) {
    std::size_t near = 0;
    for (const Vec3& v : vertices) near += scene.truth.pointDistance(v) < fail_safe ? 1 : 0;
    return static_cast<double>(near) / static_cast<double>(vertices.size());
  };
  for (const auto& [plain_id, aware_id] :
       {std::pair{"rrtstar", "tarrt"}, std::pair{"rrtstar_long", "tarrt_long"}}) {
    double share_plain = 0, share_aware = 0;
    for (int run = 0; run < 3; ++run) {
      ob::IterationTerminationCondition plain_iterations(3000), aware_iterations(3000);
      const Solved plain =
          solve(plain_id, scene, kStart, goal, body, ob::PlannerTerminationCondition(plain_iterations));
      const Solved aware =
          solve(aware_id, scene, kStart, goal, body, ob::PlannerTerminationCondition(aware_iterations));
      EXPECT_FALSE(plain.pdef->hasExactSolution());
      EXPECT_FALSE(aware.pdef->hasExactSolution());
      EXPECT_GT(aware.refined, 100u);
      const auto plain_vertices = treeVertices(*plain.configured.planner);
      const auto aware_vertices = treeVertices(*aware.configured.planner);
      ASSERT_GT(plain_vertices.size(), 500u);
      ASSERT_GT(aware_vertices.size(), 500u);
      for (const Vec3& v : aware_vertices)
        ASSERT_GT(scene.truth.clearance(v, body), 0.0) << "a vertex in collision";
      share_plain += nearShare(plain_vertices) / 3;
      share_aware += nearShare(aware_vertices) / 3;
    }
    RecordProperty(std::string("near_share_") + plain_id, std::to_string(share_plain));
    RecordProperty(std::string("near_share_") + aware_id, std::to_string(share_aware));
    EXPECT_GT(share_plain, 0.1) << plain_id << ": the world is cluttered enough to tell";
    EXPECT_LT(share_aware, 0.1 * share_plain)
        << plain_id << " " << share_plain << ", " << aware_id << " " << share_aware;
    if (std::string(aware_id) == "tarrt_long") {
      EXPECT_LT(share_aware, 0.002);
    }
  }
}

// The same through plan(), on the solution itself: intermediate waypoints (tree vertices on
// the path) keep fail_safe_distance_m from every obstacle more often than plain RRT*'s, and,
// with a range longer than the world (every vertex a sample), practically always.
TEST(TrajectoryAwareRRTstar, SolutionWaypointsKeepTheFailSafeDistanceMoreOftenThanPlainRRTstar) {
  std::ostringstream yaml;
  yaml << "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n  obstacles:\n"
       << "    - {type: box, center: [3, 5, 5], size: [0.4, 2.0, 2.0]}\n"
       << "    - {type: sphere, center: [5, 5.6, 5.3], radius: 0.8}\n"
       << "    - {type: box, center: [7, 4.4, 4.6], size: [0.4, 1.6, 1.6]}\n";
  for (double x : {2.0, 4.0, 6.0, 8.0})
    for (double y : {1.5, 3.5, 6.5, 8.5})
      yaml << "    - {type: box, center: [" << x << ", " << y << ", 5], size: [0.5, 0.5, 10]}\n";
  yaml << "robot: {shape: sphere, radius_m: 0.2}\nstart: [1, 5, 5]\ngoal: [9, 5, 5]\n";
  const std::string file = writeTestFile("tarrt_forest.yaml", yaml.str());
  const AnalyticWorld truth = AnalyticWorld::fromProblemFile(file);
  const RobotBody robot = loadProblem(file).robot;
  const double fail_safe = 0.5;
  std::map<std::string, std::pair<int, int>> kept;  // id -> (waypoints beyond fail_safe, all)
  for (int run = 0; run < 20; ++run)
    for (const char* id : {"rrtstar", "tarrt", "rrtstar_long", "tarrt_long"}) {
      const PlanResult r = planWith(id, file);
      ASSERT_TRUE(r.solved) << id << ": " << r.status;
      const auto check = truth.checkPath(r.waypoints, robot);
      EXPECT_TRUE(check.free) << id << ": " << check.describe();
      for (std::size_t i = 1; i + 1 < r.waypoints.size(); ++i) {
        kept[id].first += truth.pointDistance(r.waypoints[i]) > fail_safe ? 1 : 0;
        kept[id].second += 1;
      }
    }
  auto share = [&](const char* a, const char* b) {
    return static_cast<double>(kept[a].first + kept[b].first) / (kept[a].second + kept[b].second);
  };
  const double plain = share("rrtstar", "rrtstar_long"), aware = share("tarrt", "tarrt_long");
  const double aware_long = share("tarrt_long", "tarrt_long");
  RecordProperty("kept_share_plain", std::to_string(plain));
  RecordProperty("kept_share_aware", std::to_string(aware));
  RecordProperty("kept_share_aware_long", std::to_string(aware_long));
  EXPECT_GT(aware, plain);
  EXPECT_GE(aware_long, 0.95);
}

TEST(TrajectoryAwareRRTstar, RefineTimeKeepsImprovingTheFirstSolution) {
  const std::string file =
      writeTestFile("tarrt_refine.yaml",
                    "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n  obstacles:\n"
                    "    - {type: box, center: [5, 5, 5], size: [0.4, 4, 4]}\n"
                    "robot: {shape: sphere, radius_m: 0.2}\nstart: [1, 5, 5]\ngoal: [9, 5, 5]\n");
  // Through plan(): `termination: time_limit` lets the planner run refine_time_s past its first
  // solution (a lower bound only: a busy machine makes it longer, never shorter).
  const PlanResult r = planWith("tarrt_refine", file, 10.0);
  ASSERT_TRUE(r.solved) << r.status;
  EXPECT_GE(r.time_s, 0.3);
  const auto check = AnalyticWorld::fromProblemFile(file).checkPath(r.waypoints, loadProblem(file).robot);
  EXPECT_TRUE(check.free) << check.describe();

  // By hand: every improvement reported is at least as good as the one before, and the final
  // path is no longer than the first solution.
  const PlanningProblem problem = loadProblem(file);
  Scene scene;
  scene.world = problem.world.obstacles;
  const auto t0 = std::chrono::steady_clock::now();
  const Solved s = solve("tarrt_refine", scene, problem.start, problem.goal, problem.robot);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(s.status, ob::PlannerStatus::EXACT_SOLUTION);
  ASSERT_FALSE(s.improving_costs.empty());
  for (std::size_t i = 1; i < s.improving_costs.size(); ++i)
    EXPECT_LE(s.improving_costs[i], s.improving_costs[i - 1] + 1e-12);
  EXPECT_LE(pathLength(s.path), s.improving_costs.front() + 1e-9);
  EXPECT_GE(elapsed, 0.3);
  EXPECT_GE(s.pdef->getSolutionCount(), 2u) << "phase 1's first solution and phase 2's refined one";

  // Without refine_time_s it stops at the first solution: one solution, no refinement phase.
  const Solved first = solve("tarrt", scene, problem.start, problem.goal, problem.robot,
                             ob::timedPlannerTerminationCondition(10.0));
  EXPECT_EQ(first.status, ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(first.pdef->getSolutionCount(), 1u);
}

TEST(TrajectoryAwareRRTstar, ClearResetsTheRefinedCount) {
  Scene scene = lineScene();
  sealGoal(scene);  // a fixed number of iterations, each with a ~10% chance of refining
  ob::IterationTerminationCondition iterations(1000);
  Solved s = solve("tarrt", scene, kStart, kGoal, RobotBody::sphere(0.2),
                   ob::PlannerTerminationCondition(iterations));
  EXPECT_GT(s.refined, 0u);
  s.configured.planner->clear();
  EXPECT_EQ(refinedProperty(*s.configured.planner), 0u);
  // And it refines again on the next query (a fresh refining sampler).
  s.configured.planner->setProblemDefinition(s.pdef);
  s.pdef->clearSolutionPaths();
  ob::IterationTerminationCondition again(1000);
  s.configured.planner->solve(ob::PlannerTerminationCondition(again));
  EXPECT_GT(refinedProperty(*s.configured.planner), 0u);
}
