// Scoring the tracker's predictions against a known truth (prediction_score.hpp).
#include <mavplan/executive/prediction_score.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace mavplan;
using namespace mavplan::executive;

namespace {
MovingObstacle track(int id, double t, const Vec3& center, const Vec3& velocity) {
  MovingObstacle m;
  m.id = id;
  m.stamp_s = t;
  m.center = center;
  m.velocity_mps = velocity;
  m.radius_m = 0.7;
  return m;
}
}  // namespace

TEST(PredictionScore, AStraightMoverTrackedWithItsVelocityScoresNoErrorAndAPhantomIsCounted) {
  // One true mover at 1 m/s along +x; the track sees its face 0.3 m in front of its centre.
  PredictionScorer scorer([](double t) { return std::vector<Vec3>{Vec3(t, 0, 2)}; });
  for (int k = 0; k < 10; ++k) {
    const double t = 0.1 * k;
    scorer.observe({track(1, t, Vec3(t - 0.3, 0, 2), Vec3(1, 0, 0)),
                    track(2, t, Vec3(5, 5, 2), Vec3(0.5, 0, 0))});  // a trunk far from any mover
  }
  const PredictionScore s = scorer.score();
  EXPECT_EQ(s.matched_tracks, 1u);
  EXPECT_EQ(s.phantom_tracks, 1u);
  for (std::size_t h = 0; h < 3; ++h) {
    EXPECT_EQ(s.error_m[h].count, 10u);
    EXPECT_LT(s.error_m[h].max, 1e-9);  // the centroid's offset is no error of the model
    EXPECT_EQ(s.steady_error_m[h].count, 10u);
  }
}

TEST(PredictionScore, ATrackRepublishedWithItsOldStampIsScoredOnce) {
  PredictionScorer scorer([](double t) { return std::vector<Vec3>{Vec3(t, 0, 2)}; });
  const MovingObstacle m = track(1, 0.5, Vec3(0.5, 0, 2), Vec3(1, 0, 0));
  scorer.observe({m});
  scorer.observe({m});  // the next scan missed it
  EXPECT_EQ(scorer.score().error_m[0].count, 1u);
}

TEST(PredictionScore, AMoverTurningBackIsAnErrorButNotASteadyOne) {
  // Out along +x at 1 m/s, back from x = 1.5 at t = 1.5 s.
  PredictionScorer scorer([](double t) { return std::vector<Vec3>{Vec3(t < 1.5 ? t : 3.0 - t, 0, 2)}; });
  scorer.observe({track(1, 0.0, Vec3(0, 0, 2), Vec3(1, 0, 0))});
  const PredictionScore s = scorer.score();
  EXPECT_LT(s.error_m[0].max, 1e-9);         // at 1 s it has not turned yet
  EXPECT_NEAR(s.error_m[1].max, 1.0, 1e-9);  // at 2 s: predicted 2, really 1
  EXPECT_NEAR(s.error_m[2].max, 3.0, 1e-9);  // at 3 s: predicted 3, really 0
  EXPECT_EQ(s.steady_error_m[0].count, 1u);
  EXPECT_EQ(s.steady_error_m[1].count, 0u);  // its motion was not smooth over 2 s
  EXPECT_EQ(s.steady_error_m[2].count, 0u);
}

TEST(PredictionScore, ACirclingMoverIsSmoothMotion) {
  // 1 m/s on a 2 m circle: no step in its velocity, so every horizon is steady.
  const auto circle = [](double t) { return Vec3(2 * std::sin(t / 2), 2 - 2 * std::cos(t / 2), 2); };
  PredictionScorer scorer([&](double t) { return std::vector<Vec3>{circle(t)}; });
  MovingObstacle m = track(1, 0.0, circle(0.0), Vec3(1, 0, 0));
  m.yaw_rate_rps = 0.5;  // the right turn rate: CTRV follows the circle
  scorer.observe({m});
  const PredictionScore s = scorer.score();
  for (std::size_t h = 0; h < 3; ++h) {
    EXPECT_EQ(s.steady_error_m[h].count, 1u);
    EXPECT_LT(s.steady_error_m[h].max, 1e-6);
  }
}
