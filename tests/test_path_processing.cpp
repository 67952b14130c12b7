// Path processing: the B-spline (against an independent Cox-de Boor evaluation, endpoints,
// straightness, C1 smoothness, the convex-hull property), densify, arc-length resampling, the
// closest point, the paper's path cost, smoothing that never returns a colliding path (checked
// with the analytic oracle every millimetre, including the fallback chain), and the metrics.
#include <mavplan/bspline.hpp>
#include <mavplan/ompl_collision.hpp>
#include <mavplan/path_metrics.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world.hpp>
#include <mavplan/world_loader.hpp>

#include <ompl/util/Console.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

#include "analytic_world.hpp"
#include "scene.hpp"
#include "test_helpers.hpp"

using namespace mavplan;
using mavplan::test::AnalyticWorld;
using mavplan::test::Scene;
using mavplan::test::sourceConfig;
using mavplan::test::writeTestFile;

namespace {

// ---- Independent references.

// The Cox-de Boor recursion, straight from its definition (0/0 taken as 0), half-open spans.
double coxDeBoor(const std::vector<double>& t, std::size_t i, int p, double u) {
  if (p == 0) return t[i] <= u && u < t[i + 1] ? 1.0 : 0.0;
  double value = 0.0;
  const double left = t[i + p] - t[i];
  const double right = t[i + p + 1] - t[i + 1];
  if (left > 0.0) value += (u - t[i]) / left * coxDeBoor(t, i, p - 1, u);
  if (right > 0.0) value += (t[i + p + 1] - u) / right * coxDeBoor(t, i + 1, p - 1, u);
  return value;
}

Vec3 coxDeBoorPoint(const Path3& points, const std::vector<double>& knots, int p, double u) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) sum += coxDeBoor(knots, i, p, u) * points[i];
  return sum;
}

// The point at arc length s along a polyline, walked segment by segment.
Vec3 pointAtArcLength(const Path3& path, double s) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = (path[i] - path[i - 1]).norm();
    if (s <= len) return path[i - 1] + (len > 0.0 ? s / len : 0.0) * (path[i] - path[i - 1]);
    s -= len;
  }
  return path.back();
}

// Arc length of the point of `path` closest to p (brute force over every segment).
double arcLengthOf(const Path3& path, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity(), best_s = 0.0, s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3 ab = path[i] - path[i - 1];
    const double len = ab.norm();
    const double t = len > 0.0 ? std::clamp((p - path[i - 1]).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
    const double d = (path[i - 1] + t * ab - p).norm();
    if (d < best) best = d, best_s = s + t * len;
    s += len;
  }
  return best_s;
}

// Is p in the triangle abc (3-D: in its plane, barycentric coordinates >= 0)?
bool inTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double tol) {
  Eigen::Matrix<double, 3, 2> m;
  m << b - a, c - a;
  const Eigen::Vector2d st = m.colPivHouseholderQr().solve(p - a);
  const double residual = (m * st - (p - a)).norm();
  return residual <= tol && st.x() >= -tol && st.y() >= -tol && st.sum() <= 1.0 + tol;
}

double angleDeg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// Largest turn (degrees) between successive chords of a densely sampled curve.
double maxTurnDeg(const Path3& curve) {
  double worst = 0.0;
  for (std::size_t i = 2; i < curve.size(); ++i) {
    const Vec3 d1 = curve[i - 1] - curve[i - 2], d2 = curve[i] - curve[i - 1];
    if (d1.norm() < 1e-12 || d2.norm() < 1e-12) continue;
    worst = std::max(worst, angleDeg(d1, d2));
  }
  return worst;
}

// An uneven, non-planar control polygon (segment lengths 0.2 .. 4.9 m): non-uniform knots.
const Path3 kUneven = {Vec3(0, 0, 0),   Vec3(0.2, 0, 0), Vec3(0.4, 0.1, 0), Vec3(1, 2, 0.5), Vec3(5, 2.5, 1),
                       Vec3(5.2, 3, 3), Vec3(2, 6, 2),   Vec3(2.5, 6.4, 2), Vec3(7, 7, 0)};

// ---- Scenes: mavplan::test::Scene (scene.hpp) holds the obstacles in FclWorld and the oracle.

Aabb cube(double size) {
  Aabb b;
  b.max = Vec3::Constant(size);
  return b;
}

// A hairpin around the end of a wall (x in [0, 5], y in [4.5, 5.5]): two 90-degree turns around
// the edges at x = 5, the raw path `gap` from the wall's faces. A B-spline cuts each turn towards the
// edge (by about 0.18 of its control spacing), so a small gap makes it collide.
struct Hairpin {
  Hairpin(double radius, double gap) : scene(cube(10)), body(RobotBody::sphere(radius)) {
    scene.addBox(Vec3(2.5, 5, 5), Vec3(5, 1, 4));  // x in [0, 5], y in [4.5, 5.5]
    const double off = 0.5 + radius + gap;
    raw = {Vec3(1, 5 + off, 5), Vec3(5 + radius + gap, 5 + off, 5), Vec3(5 + radius + gap, 5 - off, 5),
           Vec3(1, 5 - off, 5)};
  }
  Scene scene;
  RobotBody body;
  Path3 raw;
};

// What smoothPath's first B-spline attempt would return: the curve through the path densified
// to `spacing`, sampled at four points per control point.
Path3 splineAttempt(const Path3& raw, double spacing) {
  const Path3 control = densify(raw, spacing);
  return BSpline(control, 2).sample(4 * control.size());
}

bool polylineFree(const Path3& path, const ObstacleQuery& world, const RobotBody& body) {
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!world.isSegmentFree(path[i - 1], path[i], body)) return false;
  return true;
}

}  // namespace

// ============================== B-spline ==============================

TEST(BSpline, EndpointsAreExactlyTheFirstAndLastControlPoints) {
  for (int degree : {1, 2, 3}) {
    const BSpline spline(kUneven, degree);
    EXPECT_EQ(spline.at(0.0), kUneven.front()) << degree;
    EXPECT_EQ(spline.at(1.0), kUneven.back()) << degree;
    EXPECT_EQ(spline.at(-0.5), kUneven.front()) << "clamped to [0, 1]";
    EXPECT_EQ(spline.at(1.5), kUneven.back());
    const Path3 samples = spline.sample(17);
    ASSERT_EQ(samples.size(), 17u);
    EXPECT_EQ(samples.front(), kUneven.front());
    EXPECT_EQ(samples.back(), kUneven.back());
  }
  EXPECT_EQ(BSpline(kUneven).sample(0).size(), 2u) << "at least the two end points";
  // NaN in, NaN out (it used to pick a span past the control points: an out-of-bounds read).
  EXPECT_FALSE(BSpline(kUneven, 2).at(std::numeric_limits<double>::quiet_NaN()).allFinite());
}

TEST(BSpline, AStraightControlPolygonGivesAStraightMonotoneCurve) {
  const Vec3 a(1, 2, 3), dir = Vec3(2, -1, 0.5).normalized();
  Path3 line;
  for (double s : {0.0, 0.1, 0.15, 2.0, 2.2, 6.0, 9.0}) line.push_back(a + s * dir);
  const BSpline spline(line, 2);
  double previous = -1.0;
  for (const Vec3& p : spline.sample(2001)) {
    const double s = (p - a).dot(dir);
    EXPECT_LT((p - (a + s * dir)).norm(), 1e-12) << "off the line at s = " << s;
    EXPECT_GE(s, previous - 1e-12) << "the curve runs backwards";
    previous = s;
  }
  EXPECT_NEAR(previous, 9.0, 1e-12);
}

TEST(BSpline, DegreeIsLoweredWhenThereAreTooFewControlPoints) {
  const BSpline two({Vec3(0, 0, 0), Vec3(2, 4, 6)}, 2);
  EXPECT_EQ(two.degree(), 1);
  EXPECT_LT((two.at(0.25) - Vec3(0.5, 1, 1.5)).norm(), 1e-12) << "degree 1 on two points: the segment";
  EXPECT_EQ(BSpline({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)}, 3).degree(), 2);
  EXPECT_EQ(BSpline(kUneven, 2).degree(), 2);
  const BSpline one({Vec3(1, 2, 3)}, 2);
  EXPECT_EQ(one.degree(), 0);
  EXPECT_EQ(one.at(0.7), Vec3(1, 2, 3));
  EXPECT_EQ(one.sample(5), Path3(5, Vec3(1, 2, 3)));
  EXPECT_THROW(BSpline(Path3{}), std::invalid_argument);
  EXPECT_THROW(BSpline(kUneven, 0), std::invalid_argument);
}

TEST(BSpline, KnotsAreClampedChordLengthAverages) {
  for (int p : {1, 2, 3}) {
    const BSpline spline(kUneven, p);
    const std::vector<double>& k = spline.knots();
    const std::size_t n = kUneven.size();
    ASSERT_EQ(k.size(), n + p + 1);
    for (int i = 0; i <= p; ++i) {
      EXPECT_EQ(k[i], 0.0);
      EXPECT_EQ(k[k.size() - 1 - i], 1.0);
    }
    EXPECT_TRUE(std::is_sorted(k.begin(), k.end()));
    // de Boor's averaging of the normalised chord-length parameters.
    std::vector<double> t(n, 0.0);
    for (std::size_t i = 1; i < n; ++i) t[i] = t[i - 1] + (kUneven[i] - kUneven[i - 1]).norm();
    for (double& v : t) v /= t.back();
    for (std::size_t j = 1; j + p < n; ++j) {
      double avg = 0.0;
      for (int i = 0; i < p; ++i) avg += t[j + i];
      EXPECT_NEAR(k[j + p], avg / p, 1e-12) << "degree " << p << " knot " << j + p;
    }
  }
  // The uneven polygon really gives uneven knots (so the next test is a non-uniform case).
  const std::vector<double> k = BSpline(kUneven, 2).knots();
  double lo = 1, hi = 0;
  for (std::size_t i = 3; i + 3 < k.size(); ++i)
    lo = std::min(lo, k[i] - k[i - 1]), hi = std::max(hi, k[i] - k[i - 1]);
  EXPECT_GT(hi, 5 * lo);
}

TEST(BSpline, MatchesAnIndependentCoxDeBoorEvaluationOnNonUniformKnots) {
  for (int p : {1, 2, 3}) {
    const BSpline spline(kUneven, p);
    const std::vector<double>& knots = spline.knots();
    for (int i = 0; i < 1000; ++i) {  // [0, 1): the recursion's half-open spans miss u = 1
      const double u = i / 1000.0;
      double sum = 0.0;
      for (std::size_t j = 0; j < kUneven.size(); ++j) {
        const double b = coxDeBoor(knots, j, p, u);
        EXPECT_GE(b, -1e-15);
        sum += b;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << "partition of unity at u = " << u;
      EXPECT_LT((spline.at(u) - coxDeBoorPoint(kUneven, knots, p, u)).norm(), 1e-12)
          << "degree " << p << " at u = " << u;
    }
    // The knots themselves (span borders, where de Boor switches span).
    for (std::size_t j = p; j + p + 1 < knots.size(); ++j)
      EXPECT_LT((spline.at(knots[j]) - coxDeBoorPoint(kUneven, knots, p, knots[j])).norm(), 1e-12);
  }
}

TEST(BSpline, QuadraticCurveIsC1NoDirectionJumps) {
  // A polygon with right-angle corners, densified as smoothPath does, and the uneven polygon.
  const Path3 corners =
      densify({Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 4, 0), Vec3(4, 4, 4), Vec3(0, 4, 4)}, 0.5);
  for (const Path3* control : {&corners, &kUneven}) {
    const Path3 curve = BSpline(*control, 2).sample(200001);
    EXPECT_LT(maxTurnDeg(curve), 1.0);
    // The same check finds the corners of the polygon itself (degree 1): the measure works.
    EXPECT_GT(maxTurnDeg(BSpline(*control, 1).sample(200001)), 30.0);
  }
}

TEST(BSpline, StaysInTheConvexHullOfTheActiveControlPoints) {
  // Degree 2: the curve on knot span [k_j, k_j+1) is a convex combination of points j-2 .. j.
  // Checked on a non-planar polygon, so "in the triangle" is a strong condition.
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> coord(-5, 5);
  for (int trial = 0; trial < 20; ++trial) {
    Path3 control;
    for (int i = 0; i < 8; ++i) control.emplace_back(coord(gen), coord(gen), coord(gen));
    const BSpline spline(control, 2);
    const std::vector<double>& k = spline.knots();
    for (int i = 0; i <= 2000; ++i) {
      const double u = i / 2000.0;
      std::size_t span = 2;
      while (span + 1 < control.size() && k[span + 1] <= u) ++span;
      const Vec3 c = spline.at(u);
      EXPECT_TRUE(inTriangle(c, control[span - 2], control[span - 1], control[span], 1e-9))
          << "trial " << trial << " u = " << u << " span " << span << ": " << c.transpose();
    }
  }
}

// ============================== densify / resample / closest ==============================

TEST(Densify, NoSegmentLongerThanTheSpacingAndEachSegmentSplitEvenly) {
  const Path3 raw = {Vec3(0, 0, 0), Vec3(1.2, 0, 0), Vec3(1.2, 0.1, 0), Vec3(1.2, 0.1, 3)};
  const Path3 dense = densify(raw, 0.5);
  // 1.2 -> 3 pieces of 0.4, 0.1 -> 1, 3 -> 6 pieces of 0.5.
  ASSERT_EQ(dense.size(), 1u + 3 + 1 + 6);
  for (std::size_t i = 1; i < dense.size(); ++i) EXPECT_LE((dense[i] - dense[i - 1]).norm(), 0.5 + 1e-12);
  EXPECT_EQ(dense[0], raw[0]);
  EXPECT_EQ(dense[3], raw[1]);
  EXPECT_EQ(dense[4], raw[2]);
  EXPECT_EQ(dense.back(), raw[3]);
  for (int i = 1; i <= 3; ++i) EXPECT_NEAR((dense[i] - dense[i - 1]).norm(), 0.4, 1e-12);
  EXPECT_NEAR(pathLength(dense), pathLength(raw), 1e-12);
  EXPECT_EQ(densify(raw, 10.0), raw) << "short segments are left alone";
  EXPECT_EQ(densify(raw, 0.0), raw) << "no spacing: unchanged";
  EXPECT_EQ(densify({Vec3(1, 1, 1)}, 0.1), Path3{Vec3(1, 1, 1)});
}

TEST(ResampleByArcLength, EqualArcLengthSpacingWithTheEndsKept) {
  const Path3 path = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(3, 0, 0), Vec3(3, 4, 0), Vec3(3, 4, 0.5)};
  const double total = pathLength(path);  // 7.5, with a zero-length segment
  for (std::size_t count : {2u, 3u, 7u, 16u, 101u}) {
    const Path3 out = resampleByArcLength(path, count);
    ASSERT_EQ(out.size(), count);
    EXPECT_EQ(out.front(), path.front());
    EXPECT_EQ(out.back(), path.back());
    for (std::size_t i = 0; i < count; ++i) {
      const double s = total * static_cast<double>(i) / (count - 1);
      EXPECT_LT((out[i] - pointAtArcLength(path, s)).norm(), 1e-9) << count << " #" << i;
      EXPECT_NEAR(arcLengthOf(path, out[i]), s, 1e-9) << count << " #" << i;
    }
  }
  EXPECT_EQ(resampleByArcLength(path, 0).size(), 2u);
  EXPECT_EQ(resampleByArcLength({Vec3(1, 2, 3)}, 4), Path3(4, Vec3(1, 2, 3)));
  EXPECT_TRUE(resampleByArcLength({}, 4).empty());
}

TEST(ClosestPointOnPath, AgreesWithBruteForceAndHandCases) {
  const Path3 path = {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 4, 0)};
  EXPECT_LT((closestPointOnPath(path, Vec3(2, 1, 1)) - Vec3(2, 0, 0)).norm(), 1e-12) << "beside a segment";
  EXPECT_LT((closestPointOnPath(path, Vec3(-3, -1, 0)) - Vec3(0, 0, 0)).norm(), 1e-12) << "before the start";
  EXPECT_LT((closestPointOnPath(path, Vec3(5, -1, 0)) - Vec3(4, 0, 0)).norm(), 1e-12) << "outside the corner";
  EXPECT_LT((closestPointOnPath(path, Vec3(3, 3, 0)) - Vec3(4, 3, 0)).norm(), 1e-12) << "inside the corner";
  EXPECT_EQ(closestPointOnPath({}, Vec3(1, 2, 3)), Vec3(1, 2, 3));
  EXPECT_EQ(closestPointOnPath({Vec3(1, 1, 1)}, Vec3(5, 5, 5)), Vec3(1, 1, 1));
  const Path3 dense = resampleByArcLength(kUneven, 200001);
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> coord(-2, 8);
  for (int i = 0; i < 100; ++i) {
    const Vec3 p(coord(gen), coord(gen), coord(gen));
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& q : dense) best = std::min(best, (q - p).norm());
    const double got = (closestPointOnPath(kUneven, p) - p).norm();
    EXPECT_LE(got, best + 1e-12);
    EXPECT_GT(got, best - 1e-4);  // the dense samples are ~1e-4 m apart
  }
}

// ============================== path cost ==============================

TEST(PathCost, IsOneForThePathItselfAndInvariantToTranslation) {
  EXPECT_DOUBLE_EQ(pathCost(kUneven, kUneven), 1.0);
  EXPECT_DOUBLE_EQ(pathCost(kUneven, kUneven, 50), 1.0);
  Path3 shifted = kUneven;
  for (Vec3& p : shifted) p += Vec3(3, -2, 7);
  EXPECT_NEAR(pathCost(shifted, kUneven), 1.0, 1e-12) << "positions are taken relative to the first point";
}

TEST(PathCost, HandComputedDetourAroundAnObstacle) {
  // Target: straight 0 -> 10 on x. Path: through (5, 5, 0). Ten points each, equal arc length.
  // Target: q_n - q_1 = 10, nine steps of 10/9: 100 + 9 (10/9)^2 = 1000/9.
  // Path (length L = 10 sqrt 2): steps L/9, but the step across the corner (samples 4 and 5,
  // each L/18 from it, at a right angle) is a chord of length sqrt 2 L/18, so the steps give
  // (8 + 1/2) L^2/81 = 1700/81; with q_n - q_1 = 10: 100 + 1700/81 = 9800/81.
  // Cost: (9800/81) / (1000/9) = 98/90.
  const Path3 target = {Vec3(0, 0, 0), Vec3(10, 0, 0)};
  const Path3 detour = {Vec3(0, 0, 0), Vec3(5, 5, 0), Vec3(10, 0, 0)};
  EXPECT_NEAR(pathCost(detour, target, 10), 98.0 / 90.0, 1e-12);

  // The same from the paper's matrix form: q^T A q summed over the axes, A = tridiag(-1, 2, -1).
  auto matrixForm = [](const Path3& path) {
    const Path3 q = resampleByArcLength(path, 10);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(10, 10);
    for (int i = 0; i < 10; ++i) {
      a(i, i) = 2;
      if (i > 0) a(i, i - 1) = a(i - 1, i) = -1;
    }
    Eigen::MatrixXd m(10, 3);
    for (int i = 0; i < 10; ++i) m.row(i) = (q[i] - q[0]).transpose();
    return (m.transpose() * a * m).trace();
  };
  EXPECT_NEAR(matrixForm(target), 1000.0 / 9.0, 1e-9);
  EXPECT_NEAR(matrixForm(detour), 9800.0 / 81.0, 1e-9);
  EXPECT_NEAR(pathCost(kUneven, detour, 10), matrixForm(kUneven) / matrixForm(detour), 1e-12);
  EXPECT_GT(pathCost(detour, target), 1.0) << "a detour costs more than the target";
}

TEST(PathCost, IsNaNWithoutATargetToCompareWith) {
  EXPECT_TRUE(std::isnan(pathCost(kUneven, {Vec3(1, 1, 1)})));
  EXPECT_TRUE(std::isnan(pathCost(kUneven, {Vec3(1, 1, 1), Vec3(1, 1, 1)}))) << "zero-length target";
  EXPECT_TRUE(std::isnan(pathCost(kUneven, {})));
  EXPECT_TRUE(std::isnan(pathCost({}, kUneven)));
}

// ============================== smoothing ==============================

TEST(SmoothPath, FallbackChainBSplineThenShortcutThenRaw) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  // A tiny body 1 mm from the wall's faces: the spline cuts the turns by more than that even at
  // the finest spacing smoothPath tries (0.5 m halved three times), so it falls back.
  const Hairpin tight(0.01, 0.001);
  ASSERT_TRUE(polylineFree(tight.raw, *tight.scene.world, tight.body));
  for (double spacing : {0.5, 0.25, 0.125, 0.0625})
    ASSERT_FALSE(polylineFree(splineAttempt(tight.raw, spacing), *tight.scene.world, tight.body))
        << "precondition: the spline at spacing " << spacing << " collides";
  const auto si = makeSpaceInformation(tight.scene.bounds, tight.scene.world, tight.body);
  const SmoothingResult shortcut =
      smoothPath(tight.raw, Smoothing::BSpline, *tight.scene.world, tight.body, si);
  EXPECT_EQ(shortcut.used, "shortcut");
  auto check = tight.scene.truth.checkPath(shortcut.path, tight.body);
  EXPECT_TRUE(check.free) << check.describe();
  EXPECT_EQ(shortcut.path.front(), tight.raw.front());
  EXPECT_EQ(shortcut.path.back(), tight.raw.back());

  // Without a SpaceInformation there is no shortcutting: the raw path, unchanged.
  const SmoothingResult none =
      smoothPath(tight.raw, Smoothing::BSpline, *tight.scene.world, tight.body, nullptr);
  EXPECT_EQ(none.used, "none");
  EXPECT_EQ(none.path, tight.raw);

  // A bigger body: the first spacing (0.5 m) cuts into the wall, a halved one does not.
  const Hairpin loose(0.1, 0.001);
  ASSERT_TRUE(polylineFree(loose.raw, *loose.scene.world, loose.body));
  ASSERT_FALSE(polylineFree(splineAttempt(loose.raw, 0.5), *loose.scene.world, loose.body))
      << "precondition: the first attempt collides";
  const SmoothingResult halved =
      smoothPath(loose.raw, Smoothing::BSpline, *loose.scene.world, loose.body, nullptr);
  EXPECT_EQ(halved.used, "bspline");
  check = loose.scene.truth.checkPath(halved.path, loose.body);
  EXPECT_TRUE(check.free) << check.describe();
  EXPECT_GT(halved.path.size(), loose.raw.size());
}

TEST(SmoothPath, MethodsAndShortPaths) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  Scene scene(cube(10));
  scene.addBox(Vec3(5, 5, 5), Vec3(1, 1, 1));
  const RobotBody body = RobotBody::sphere(0.2);
  const auto si = makeSpaceInformation(scene.bounds, scene.world, body);
  const Path3 raw = {Vec3(1, 1, 1), Vec3(1, 9, 1), Vec3(9, 9, 1), Vec3(9, 9, 9)};
  const SmoothingResult spline = smoothPath(raw, Smoothing::BSpline, *scene.world, body, si);
  EXPECT_EQ(spline.used, "bspline");
  EXPECT_LT(pathLength(spline.path), pathLength(raw)) << "corners are rounded";
  EXPECT_EQ(spline.path.front(), raw.front());
  EXPECT_EQ(spline.path.back(), raw.back());
  const SmoothingResult shortcut = smoothPath(raw, Smoothing::Shortcut, *scene.world, body, si);
  EXPECT_EQ(shortcut.used, "shortcut");
  EXPECT_LE(pathLength(shortcut.path), pathLength(raw) + 1e-9);
  const SmoothingResult both = smoothPath(raw, Smoothing::ShortcutBSpline, *scene.world, body, si);
  EXPECT_EQ(both.used, "shortcut_bspline");
  EXPECT_LT(pathLength(both.path), pathLength(spline.path)) << "the spline of the shortcut path is shorter";
  EXPECT_EQ(both.path.front(), raw.front());
  EXPECT_EQ(both.path.back(), raw.back());
  const SmoothingResult none = smoothPath(raw, Smoothing::None, *scene.world, body, si);
  EXPECT_EQ(none.used, "none");
  EXPECT_EQ(none.path, raw);
  // Two points: nothing to smooth.
  const SmoothingResult line = smoothPath({raw[0], raw[1]}, Smoothing::BSpline, *scene.world, body, si);
  EXPECT_EQ(line.used, "none");
  EXPECT_EQ(line.path, (Path3{raw[0], raw[1]}));
  EXPECT_STREQ(toString(Smoothing::BSpline), "bspline");
  EXPECT_STREQ(toString(Smoothing::Shortcut), "shortcut");
  EXPECT_STREQ(toString(Smoothing::ShortcutBSpline), "shortcut_bspline");
  EXPECT_STREQ(toString(Smoothing::None), "none");
}

// A wide detour round a box: one greedy pull along the detour's own points keeps a corner
// halfway along its top; pulled again along its own segments the string tightens round the
// box's corners (the taut path is about 9.9 m for the 0.2 m body).
TEST(SmoothPath, ShortcutPullsTheStringTautRoundCorners) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  Scene scene(cube(10));
  scene.addBox(Vec3(5, 5, 5), Vec3(1, 2.5, 1));
  const RobotBody body = RobotBody::sphere(0.2);
  const auto si = makeSpaceInformation(scene.bounds, scene.world, body);
  const Path3 raw = {Vec3(1, 5, 5), Vec3(3, 9, 5), Vec3(7, 9, 5), Vec3(9, 5, 5)};
  ASSERT_TRUE(polylineFree(raw, *scene.world, body));
  const SmoothingResult s = smoothPath(raw, Smoothing::ShortcutBSpline, *scene.world, body, si);
  const auto check = scene.truth.checkPath(s.path, body);
  EXPECT_TRUE(check.free) << check.describe();
  EXPECT_LT(pathLength(s.path), 10.4) << s.used;  // 10.54 m with one pull, 10.31 m now
  EXPECT_GT(pathLength(s.path), 9.8) << "no shorter than the taut path";
}

// Random free polylines that hug obstacles (vertices 1 mm to 0.3 m from them) in cluttered
// worlds, for sphere and box bodies: whatever smoothing returns is free by the oracle.
TEST(SmoothPath, NeverReturnsACollidingPathOnRandomHuggingPolylines) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  std::mt19937 gen(2024);
  std::uniform_real_distribution<double> u01(0, 1);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(gen); };
  std::map<std::string, int> used;
  int paths = 0;
  for (int w = 0; w < 12; ++w) {
    Scene scene(cube(10));
    for (int i = 0; i < 10; ++i)
      scene.addBox(Vec3(in(1, 9), in(1, 9), in(1, 9)), Vec3(in(0.2, 2.5), in(0.2, 2.5), in(0.2, 2.5)));
    for (int i = 0; i < 6; ++i) scene.addSphere(Vec3(in(1, 9), in(1, 9), in(1, 9)), in(0.2, 1.2));
    for (int i = 0; i < 4; ++i) scene.addCylinder(Vec3(in(1, 9), in(1, 9), in(2, 8)), in(0.1, 0.8), in(1, 6));
    const RobotBody body =
        w % 3 == 2 ? RobotBody::box(Vec3(0.4, 0.3, 0.2)) : RobotBody::sphere(in(0.05, 0.3));
    const auto si = makeSpaceInformation(scene.bounds, scene.world, body);

    std::vector<Vec3> hugging;
    while (hugging.size() < 300) {
      const Vec3 p(in(0.5, 9.5), in(0.5, 9.5), in(0.5, 9.5));
      const double c = scene.world->clearance(p, body);
      if (c > 0.001 && c < 0.3 && scene.world->isFree(p, body)) hugging.push_back(p);
    }
    for (int k = 0; k < 10; ++k) {
      Path3 raw{hugging[gen() % hugging.size()]};
      for (int tries = 0; tries < 2000 && raw.size() < 12; ++tries) {
        const Vec3& next = hugging[gen() % hugging.size()];
        const double d = (next - raw.back()).norm();
        if (d > 0.3 && d < 3.0 && scene.world->isSegmentFree(raw.back(), next, body)) raw.push_back(next);
      }
      if (raw.size() < 3) continue;
      ++paths;
      const auto raw_check = scene.truth.checkPath(raw, body);
      ASSERT_TRUE(raw_check.free) << "the raw path itself (FclWorld and the oracle disagree): "
                                  << raw_check.describe();
      for (Smoothing method : {Smoothing::BSpline, Smoothing::Shortcut, Smoothing::ShortcutBSpline}) {
        const SmoothingResult s = smoothPath(raw, method, *scene.world, body, si);
        ++used[s.used];
        const auto check = scene.truth.checkPath(s.path, body);
        EXPECT_TRUE(check.free) << "world " << w << " path " << k << " " << toString(method) << " -> "
                                << s.used << ": " << check.describe();
        EXPECT_EQ(s.path.front(), raw.front());
        EXPECT_EQ(s.path.back(), raw.back());
      }
    }
  }
  EXPECT_GT(paths, 60);
  EXPECT_GT(used["bspline"], 0);
  EXPECT_GT(used["shortcut"], 0);
  std::ostringstream summary;
  for (const auto& [k, v] : used) summary << k << "=" << v << " ";
  RecordProperty("used", summary.str());
}

// Raw paths from a real planner on random cluttered worlds, smoothed by plan() itself.
TEST(SmoothPath, PlannedPathsSmoothedByPlanAreFree) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  const PlannerRegistry registry = PlannerRegistry::fromFile(
      writeTestFile("smoothing_planners.yaml",
                    "planners:\n"
                    "  rrtconnect: {type: ompl::geometric::RRTConnect, params: {range: 1.0}}\n"
                    "  rrtstar_shortcut: {type: ompl::geometric::RRTstar, smooth: shortcut}\n"));
  std::mt19937 gen(99);
  std::uniform_real_distribution<double> u01(0, 1);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(gen); };
  int solved = 0;
  for (int w = 0; w < 10; ++w) {
    std::ostringstream yaml;
    yaml << "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n  obstacles:\n";
    for (int i = 0; i < 14; ++i)
      yaml << "    - {type: box, center: [" << in(2, 8) << ", " << in(1, 9) << ", " << in(1, 9)
           << "], size: [" << in(0.3, 3) << ", " << in(0.3, 3) << ", " << in(0.3, 3) << "]}\n";
    for (int i = 0; i < 5; ++i)
      yaml << "    - {type: cylinder, center: [" << in(2, 8) << ", " << in(1, 9)
           << ", 5], radius: " << in(0.2, 0.7) << ", height: 10}\n";
    yaml << "robot: {shape: sphere, radius_m: 0.25}\nstart: [0.5, 0.5, 0.5]\ngoal: [9.5, 9.5, 9.5]\n";
    const std::string file = writeTestFile("smoothing_random_" + std::to_string(w) + ".yaml", yaml.str());
    const PlanningProblem problem = loadProblem(file);
    const AnalyticWorld truth = AnalyticWorld::fromProblemFile(file);
    for (const char* id : {"rrtconnect", "rrtstar_shortcut"}) {
      PlanRequest request;
      request.planner_id = id;
      request.time_limit_s = 2.0;
      PlanResult r;
      try {
        r = plan(registry, problem, request);
      } catch (const PlanningQueryError&) {
        break;  // a random box covers the start or goal: skip this world
      }
      if (!r.solved) continue;
      ++solved;
      ASSERT_FALSE(r.smoothed_waypoints.empty());
      const auto check = truth.checkPath(r.smoothed_waypoints, problem.robot);
      EXPECT_TRUE(check.free) << id << " on world " << w << " (" << r.metrics.smoothing
                              << "): " << check.describe();
      EXPECT_EQ(r.smoothed_waypoints.front(), r.waypoints.front());
      EXPECT_EQ(r.smoothed_waypoints.back(), r.waypoints.back());
      if (r.waypoints.size() < 3) {
        EXPECT_EQ(r.metrics.smoothing, "none");
      } else if (std::string(id) == "rrtstar_shortcut") {
        EXPECT_EQ(r.metrics.smoothing, "shortcut");
      } else {
        EXPECT_NE(r.metrics.smoothing, "none") << "a B-spline or, failing that, a shortcut";
      }
      EXPECT_NEAR(r.metrics.smoothed_length_m, pathLength(r.smoothed_waypoints), 1e-9);
      EXPECT_NEAR(r.metrics.length_m, r.length_m, 1e-9);
      EXPECT_GT(r.metrics.min_clearance_m, 0.0);
    }
  }
  EXPECT_GT(solved, 10);
}

// ============================== metrics ==============================

TEST(ComputeMetrics, ClearanceMatchesTheOracleAndDeviationIsZeroOnTheTarget) {
  Scene scene(cube(10));
  scene.addBox(Vec3(5, 5, 5), Vec3(2, 2, 2));
  scene.addSphere(Vec3(2, 8, 5), 0.5);
  const RobotBody body = RobotBody::sphere(0.3);
  // Passes the box's faces at 0.5 m and the sphere at 0.5 m (clearance 0.2 for the body).
  const Path3 path = {Vec3(1, 1, 5), Vec3(5, 3.5, 5), Vec3(7.5, 3.5, 5), Vec3(7.5, 7, 4), Vec3(2, 7, 5)};
  const SmoothingResult smoothed{path, "none"};
  const double step = 0.05;
  const PathMetrics m = computeMetrics(path, smoothed, path, *scene.world, body, step);
  const auto oracle = scene.truth.checkPath(path, body, 1e-4);
  ASSERT_TRUE(oracle.free);
  // Sampled every `step`: never below the true minimum, and within step/2 of it (1-Lipschitz).
  EXPECT_GE(m.min_clearance_m, oracle.min_clearance - 1e-4);
  EXPECT_LE(m.min_clearance_m, oracle.min_clearance + 0.5 * step + 1e-6);
  EXPECT_NEAR(m.min_clearance_m, 0.2, 0.5 * step);
  EXPECT_NEAR(m.mean_deviation_m, 0.0, 1e-12);
  EXPECT_NEAR(m.max_deviation_m, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.path_cost, 1.0);
  EXPECT_DOUBLE_EQ(m.length_m, pathLength(path));
  EXPECT_DOUBLE_EQ(m.smoothed_length_m, pathLength(path));
  EXPECT_EQ(m.smoothing, "none");
}

TEST(ComputeMetrics, DeviationFromAParallelTargetAndRawVersusSmoothedLengths) {
  FclWorld empty;
  const RobotBody body = RobotBody::sphere(0.2);
  const Path3 raw = {Vec3(0, 1, 0), Vec3(5, 3, 0), Vec3(10, 1, 0)};
  const Path3 smoothed = {Vec3(0, 1, 0), Vec3(10, 1, 0)};
  const Path3 target = {Vec3(-5, 0, 0), Vec3(20, 0, 0)};
  const PathMetrics m = computeMetrics(raw, {smoothed, "bspline"}, target, empty, body, 0.1);
  EXPECT_NEAR(m.mean_deviation_m, 1.0, 1e-12);
  EXPECT_NEAR(m.max_deviation_m, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.length_m, pathLength(raw));
  EXPECT_DOUBLE_EQ(m.smoothed_length_m, 10.0);
  EXPECT_EQ(m.smoothing, "bspline");
  EXPECT_EQ(m.min_clearance_m, std::numeric_limits<double>::infinity()) << "empty world";
  EXPECT_TRUE(
      std::isnan(computeMetrics(raw, {smoothed, "none"}, {Vec3::Zero()}, empty, body, 0.1).path_cost));
}
