// The ellipsoid sampler plugin (the improved RRT*'s X_reduced), only through the plugin loader:
// samples stay inside the ellipsoid and the bounds, are uniform, the long axis points from start
// to goal, the fallbacks and the vehicle sphere fire when they should, and real planners draw
// from it. The sampler's RNG is OMPL's (unseeded here), so statistical checks use +-5 sigma.
#include <mavplan/fast_random.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <map>
#include <random>

#include "analytic_world.hpp"
#include "test_helpers.hpp"

using namespace mavplan;
using mavplan::test::writeTestFile;

namespace {

const PluginCatalog& catalog() {
  static const PluginCatalog c(PluginCatalog::searchPath());
  return c;
}

const PluginEntry& entry() { return catalog().find(PluginKind::Sampler, "mavplan::EllipsoidSampler"); }

// The expected X_reduced, independent of the plugin's rotation: a point's squared "radius" is
// (t/a)^2 + (|perpendicular|/b)^2 with t its coordinate along goal - start from the centre.
struct Ellipsoid {
  Vec3 center, axis;  // axis: unit, or zero for a sphere
  double a, b;        // semi-axes along and across the axis
  Ellipsoid(const Vec3& start, const Vec3& goal, double margin, double conjugate_diameter)
      : center(0.5 * (start + goal)), b(0.5 * conjugate_diameter) {
    const double length = (goal - start).norm();
    axis = length > 1e-9 ? Vec3((goal - start) / length) : Vec3::Zero();
    a = length > 1e-9 ? 0.5 * (length + margin) : b;
  }
  double along(const Vec3& x) const { return (x - center).dot(axis); }
  double q(const Vec3& x) const {
    const Vec3 d = x - center;
    const double t = d.dot(axis);
    return t * t / (a * a) + (d - t * axis).squaredNorm() / (b * b);
  }
  double volume() const { return 4.0 / 3.0 * M_PI * a * b * b; }
};

struct Query {
  Query(const Vec3& s, const Vec3& g) : start(s), goal(g) {}
  Vec3 start, goal;
  Aabb bounds{Vec3::Zero(), Vec3::Constant(10)};
  ObstacleQueryPtr obstacles;
  std::map<std::string, ParamValue> params;
};

std::vector<Vec3> draw(const Query& s, int n) {
  ParamValues values = defaultParamValues(entry().cls->params);
  for (const auto& [k, v] : s.params) values.set(k, v);
  PlanningContext context;
  context.start = s.start;
  context.goal = s.goal;
  context.bounds = s.bounds;
  context.obstacles = s.obstacles;
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
  ompl::base::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(i, s.bounds.min[i]);
    bounds.setHigh(i, s.bounds.max[i]);
  }
  space->setBounds(bounds);
  auto sampler = makeSamplerAllocator(entry(), values, context)(space.get());
  ompl::base::State* state = space->allocState();
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    sampler->sampleUniform(state);
    const auto* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
    out.emplace_back(v[0], v[1], v[2]);
  }
  space->freeState(state);
  return out;
}

template <class F>
double share(const std::vector<Vec3>& pts, F&& pred) {
  double k = 0;
  for (const Vec3& p : pts) k += pred(p) ? 1 : 0;
  return k / static_cast<double>(pts.size());
}

// +-5 sigma of a binomial share with probability p over n draws.
double tol(double p, std::size_t n) { return 5.0 * std::sqrt(p * (1 - p) / static_cast<double>(n)); }

// Axis directions plus random ones (own fixed-seed generator: OMPL's seed is left alone).
std::vector<Vec3> directions() {
  std::vector<Vec3> dirs = {Vec3::UnitX(),
                            -Vec3::UnitX(),
                            Vec3::UnitY(),
                            -Vec3::UnitY(),
                            Vec3::UnitZ(),
                            -Vec3::UnitZ(),
                            Vec3(1e-9, 0, 1).normalized(),
                            Vec3(0, 1e-9, -1).normalized()};
  std::mt19937 gen(7);
  std::normal_distribution<double> n01;
  for (int i = 0; i < 16; ++i) dirs.push_back(Vec3(n01(gen), n01(gen), n01(gen)).normalized());
  return dirs;
}

const std::map<std::string, ParamValue> kOnlyEllipsoid = {{"fallback_probability", 0.0},
                                                          {"vehicle_sphere_probability", 0.0}};

}  // namespace

TEST(EllipsoidSampler, DeclaresItsParametersWithUnits) {
  std::map<std::string, std::string> units;
  for (const ParamSpec& p : entry().cls->params) units[p.name] = p.unit;
  const std::map<std::string, std::string> expected = {
      {"conjugate_diameter_m", "m"},     {"transverse_margin_m", "m"},     {"fallback_probability", ""},
      {"near_obstacle_distance_m", "m"}, {"vehicle_sphere_radius_m", "m"}, {"vehicle_sphere_probability", ""},
      {"max_bound_rejections", ""}};
  EXPECT_EQ(units, expected);
  EXPECT_DOUBLE_EQ(defaultParamValues(entry().cls->params).getDouble("conjugate_diameter_m"),
                   4.0);  // the paper's d
}

TEST(EllipsoidSampler, EverySampleIsInsideTheEllipsoidAndTheBounds) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> centre(2, 8), length(0.5, 8);
  for (const Vec3& dir : directions()) {
    const Vec3 c(centre(gen), centre(gen), centre(gen));
    const double l = length(gen);
    Query s(c - 0.5 * l * dir, c + 0.5 * l * dir);
    s.params = kOnlyEllipsoid;
    s.params["max_bound_rejections"] =
        std::int64_t{10000};  // the ellipsoid pokes out: reject, never fall back
    const Ellipsoid e(s.start, s.goal, 1.0, 4.0);
    for (const Vec3& p : draw(s, 2000)) {
      ASSERT_LE(e.q(p), 1 + 1e-9) << "direction " << dir.transpose() << ", sample " << p.transpose();
      ASSERT_TRUE(s.bounds.contains(p)) << p.transpose();
    }
  }
  Query same{Vec3(5, 5, 5), Vec3(5, 5, 5)};  // start == goal: a sphere of the conjugate diameter
  same.params = kOnlyEllipsoid;
  same.params["conjugate_diameter_m"] = 3.0;
  const auto pts = draw(same, 5000);
  double max_r = 0;
  for (const Vec3& p : pts) max_r = std::max(max_r, (p - same.start).norm());
  EXPECT_LE(max_r, 1.5 + 1e-9);
  EXPECT_GT(max_r, 1.45);  // and fills it
}

TEST(EllipsoidSampler, SamplesAreUniformInTheEllipsoid) {
  for (const Vec3& dir : {Vec3(Vec3::UnitZ()), Vec3(0.3, -0.5, 0.8).normalized()}) {
    Query s{Vec3(5, 5, 5) - 2.5 * dir, Vec3(5, 5, 5) + 2.5 * dir};
    s.params = kOnlyEllipsoid;
    const Ellipsoid e(s.start, s.goal, 1.0, 4.0);
    const auto pts = draw(s, 40000);
    // Uniform in volume: the concentric ellipsoid scaled by k holds k^3 of the samples.
    for (double k : {0.5, 0.8}) {
      const double p = k * k * k;
      EXPECT_NEAR(share(pts, [&](const Vec3& x) { return e.q(x) <= k * k; }), p, tol(p, pts.size())) << k;
    }
    EXPECT_NEAR(share(pts, [&](const Vec3& x) { return e.along(x) > 0; }), 0.5, tol(0.5, pts.size()));
    // Across the axis too: the half-space on one side of a plane through the axis.
    const Vec3 side = dir.unitOrthogonal();
    EXPECT_NEAR(share(pts, [&](const Vec3& x) { return (x - e.center).dot(side) > 0; }), 0.5,
                tol(0.5, pts.size()));
  }
}

TEST(EllipsoidSampler, LongAxisPointsFromStartToGoal) {
  for (const Vec3& dir : directions()) {
    Query s{Vec3(5, 5, 5) - 3 * dir, Vec3(5, 5, 5) + 3 * dir};
    s.bounds = Aabb{Vec3::Constant(-10), Vec3::Constant(20)};
    s.params = kOnlyEllipsoid;
    const auto pts = draw(s, 20000);
    Vec3 mean = Vec3::Zero();
    for (const Vec3& p : pts) mean += p / pts.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3& p : pts) cov += (p - mean) * (p - mean).transpose() / pts.size();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Vec3 principal = eig.eigenvectors().col(2);  // eigenvalues ascend
    EXPECT_GT(std::abs(principal.dot(dir)), 0.99) << "direction " << dir.transpose();
    // Variance along a semi-axis s of a uniform solid ellipsoid: s^2 / 5 (a = (6 + 1) / 2 along,
    // b = 2 across). A squared unit-ball coordinate has standard deviation 0.214: +-5 sigma.
    const double sigma = 0.214 / std::sqrt(static_cast<double>(pts.size()));
    EXPECT_NEAR(eig.eigenvalues()[2], 3.5 * 3.5 / 5, 5 * 3.5 * 3.5 * sigma) << dir.transpose();
    EXPECT_NEAR(eig.eigenvalues()[0] + eig.eigenvalues()[1], 2 * 2.0 * 2.0 / 5, 10 * 2.0 * 2.0 * sigma)
        << dir.transpose();
  }
}

TEST(EllipsoidSampler, FallbackDrawsFromTheWholeSpace) {
  Query s{Vec3(2, 5, 5), Vec3(8, 5, 5)};
  const Ellipsoid e(s.start, s.goal, 1.0, 4.0);
  const double outside = 1 - e.volume() / 1000;  // a whole-space draw misses the ellipsoid
  for (double fallback : {0.0, 0.5, 1.0}) {
    s.params = kOnlyEllipsoid;
    s.params["fallback_probability"] = fallback;
    const auto pts = draw(s, 20000);
    const double p = fallback * outside;
    EXPECT_NEAR(share(pts, [&](const Vec3& x) { return e.q(x) > 1 + 1e-9; }), p, tol(p, pts.size()) + 1e-12)
        << fallback;
    EXPECT_EQ(share(pts, [&](const Vec3& x) { return s.bounds.contains(x); }), 1.0);
  }
}

TEST(EllipsoidSampler, BoundsRejectionFallsBackInsteadOfSpinning) {
  // Entirely outside the bounds: every draw ends as a whole-space sample.
  Query out{Vec3(-10, -10, -10), Vec3(-6, -10, -10)};
  out.params = kOnlyEllipsoid;
  const Ellipsoid e_out(out.start, out.goal, 1.0, 4.0);
  for (const Vec3& p : draw(out, 2000)) {
    ASSERT_TRUE(out.bounds.contains(p)) << p.transpose();
    ASSERT_GT(e_out.q(p), 1.0);
  }
  // A sphere at a corner of the bounds: 1/8 of each draw lands inside. With one try per sample,
  // the other 7/8 fall back to the whole space, which rarely hits the sphere's corner.
  Query corner{Vec3::Zero(), Vec3::Zero()};
  corner.params = kOnlyEllipsoid;
  const Ellipsoid e(corner.start, corner.goal, 1.0, 4.0);
  corner.params["max_bound_rejections"] = std::int64_t{1};
  auto pts = draw(corner, 20000);
  const double p = 1.0 / 8 + 7.0 / 8 * (e.volume() / 8 / 1000);
  EXPECT_NEAR(share(pts, [&](const Vec3& x) { return e.q(x) <= 1; }), p, tol(p, pts.size()));
  EXPECT_EQ(share(pts, [&](const Vec3& x) { return corner.bounds.contains(x); }), 1.0);
  // Enough tries: rejection alone keeps every sample in the sphere's part inside the bounds.
  corner.params["max_bound_rejections"] = std::int64_t{1000};
  pts = draw(corner, 5000);
  EXPECT_EQ(share(pts, [&](const Vec3& x) { return e.q(x) <= 1 + 1e-9 && corner.bounds.contains(x); }), 1.0);
}

TEST(EllipsoidSampler, VehicleSphereOnlyWhenTheStartIsNearAnObstacle) {
  auto world = std::make_shared<FclWorld>(0.1);
  world->addBox(Vec3(2, 3.5, 5), Vec3::Constant(1.0));  // its face is 1 m beside the start
  Query s{Vec3(2, 5, 5), Vec3(8, 5, 5)};
  s.obstacles = world;
  const Ellipsoid e(s.start, s.goal, 1.0, 4.0);
  const double r = 2.5;
  const auto params = [&](double near_distance) {
    return std::map<std::string, ParamValue>{{"fallback_probability", 0.0},
                                             {"vehicle_sphere_probability", 1.0},
                                             {"vehicle_sphere_radius_m", r},
                                             {"near_obstacle_distance_m", near_distance}};
  };
  s.params = params(1.5);  // near: every draw from the ball around the start, uniformly
  auto pts = draw(s, 20000);
  EXPECT_EQ(share(pts, [&](const Vec3& x) { return (x - s.start).norm() <= r + 1e-9; }), 1.0);
  EXPECT_NEAR(share(pts, [&](const Vec3& x) { return (x - s.start).norm() <= r / 2; }), 0.125,
              tol(0.125, pts.size()));
  EXPECT_GT(share(pts, [&](const Vec3& x) { return e.q(x) > 1; }), 0.1);  // the ball reaches behind the start
  s.params = params(0.5);  // the same obstacle is now too far: the ellipsoid only
  pts = draw(s, 20000);
  EXPECT_EQ(share(pts, [&](const Vec3& x) { return e.q(x) <= 1 + 1e-9; }), 1.0);
  s.obstacles = nullptr;  // no obstacle information at all
  s.params = params(1.5);
  pts = draw(s, 5000);
  EXPECT_EQ(share(pts, [&](const Vec3& x) { return e.q(x) <= 1 + 1e-9; }), 1.0);
  // A mixture: half of the draws from the ball.
  s.obstacles = world;
  s.params = params(1.5);
  s.params["vehicle_sphere_probability"] = 0.5;
  pts = draw(s, 20000);
  Query ball = s;
  ball.params = params(1.5);
  const double ball_only = share(draw(ball, 20000), [&](const Vec3& x) { return e.q(x) > 1; });
  EXPECT_NEAR(share(pts, [&](const Vec3& x) { return e.q(x) > 1; }), 0.5 * ball_only, 0.02);
}

TEST(EllipsoidSampler, RejectsAnythingButA3DRealVectorSpace) {
  auto alloc = makeSamplerAllocator(entry(), defaultParamValues(entry().cls->params), PlanningContext{});
  ompl::base::RealVectorStateSpace plane(2);
  plane.setBounds(0, 1);
  EXPECT_THROW(alloc(&plane), ompl::Exception);
}

TEST(EllipsoidSampler, RealPlannersDrawFromItAndStayInsideTheEllipsoid) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const std::string problem_file =
      writeTestFile("ellipsoid_slab.yaml",
                    "world:\n"
                    "  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n"
                    "  obstacles:\n"
                    "    - {type: box, center: [5, 5, 5], size: [0.2, 2.0, 2.0]}\n"
                    "robot: {shape: sphere, radius_m: 0.2}\n"
                    "start: [2, 5, 5]\n"
                    "goal: [8, 5, 5]\n");
  const PlannerRegistry registry = PlannerRegistry::fromFile(writeTestFile(
      "ellipsoid_planners.yaml",
      "samplers:\n"
      "  ellipse:\n"
      "    type: mavplan::EllipsoidSampler\n"
      "    params: {conjugate_diameter_m: 4.0, transverse_margin_m: 1.0, fallback_probability: 0.0,\n"
      "             vehicle_sphere_probability: 0.0}\n"
      "planners:\n"
      "  rrtconnect_ellipse: {type: ompl::geometric::RRTConnect, sampler: ellipse}\n"
      "  rrtstar_ellipse: {type: ompl::geometric::RRTstar, sampler: ellipse}\n"));
  const PlanningProblem problem = loadProblem(problem_file);
  const Ellipsoid e(problem.start, problem.goal, 1.0, 4.0);
  const auto truth = mavplan::test::AnalyticWorld::fromProblemFile(problem_file);
  for (const char* id : {"rrtconnect_ellipse", "rrtstar_ellipse"}) {
    PlanRequest request;
    request.planner_id = id;
    request.time_limit_s = 5.0;
    const PlanResult r = plan(registry, problem, request);
    ASSERT_TRUE(r.solved) << id << ": " << r.status;
    EXPECT_EQ(r.sampler_id, "ellipse");
    EXPECT_GT(r.sampler_samples, 0u) << id;
    ASSERT_GE(r.waypoints.size(), 3u) << id;  // the slab blocks the straight line
    // Tree vertices are start, goal and steps toward samples: convex combinations of points
    // inside the (convex) ellipsoid.
    for (const Vec3& w : r.waypoints) EXPECT_LE(e.q(w), 1 + 1e-9) << id << ": " << w.transpose();
    const auto check = truth.checkPath(r.waypoints, problem.robot);
    EXPECT_TRUE(check.free) << id << ": " << check.describe();
  }
}

// The samplers' fast stream (mavplan/fast_random.hpp): the ranges it promises, uniform in the
// unit ball (the share within radius k is k³), and one seed, one stream.
TEST(FastRandom, RangesBallAndSeed) {
  FastRandom a(12345), b(12345), c(54321);
  int equal = 0;
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform01(), v = b.uniform01(), w = c.uniform01();
    ASSERT_EQ(u, v);
    equal += u == w;
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double s = a.uniformSigned();
    b.uniformSigned();
    ASSERT_GE(s, -1.0);
    ASSERT_LT(s, 1.0);
  }
  EXPECT_LT(equal, 2) << "another seed, another stream";
  std::vector<Vec3> ball;
  for (int i = 0; i < 40000; ++i) ball.push_back(a.inUnitBall());
  for (const Vec3& p : ball) ASSERT_LE(p.squaredNorm(), 1.0);
  for (double k : {0.5, 0.8}) {
    const double p = k * k * k;
    EXPECT_NEAR(share(ball, [&](const Vec3& x) { return x.norm() <= k; }), p, tol(p, ball.size())) << k;
  }
  EXPECT_NEAR(share(ball, [](const Vec3& x) { return x.x() > 0; }), 0.5, tol(0.5, ball.size()));
}
