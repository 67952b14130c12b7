#include <mavplan/executive/prediction_score.hpp>

#include <cmath>
#include <limits>
#include <utility>

namespace mavplan::executive {

PredictionScorer::PredictionScorer(Truth truth, double gate_m) : truth_(std::move(truth)), gate_m_(gate_m) {}

void PredictionScorer::observe(const std::vector<MovingObstacle>& movers) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const MovingObstacle& m : movers) {
    // A track the last scan missed is published again with its old stamp: scored once.
    auto [last, fresh] = last_stamp_.try_emplace(m.id, m.stamp_s);
    if (!fresh && last->second >= m.stamp_s) continue;
    last->second = m.stamp_s;
    const std::vector<Vec3> now = truth_(m.stamp_s);
    std::size_t best = now.size();
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < now.size(); ++k) {
      const double d = horizontalNorm(now[k] - m.center);
      if (d < best_d) best_d = d, best = k;
    }
    if (best == now.size() || best_d > m.radius_m + gate_m_) {
      phantom_.insert(m.id);
      continue;
    }
    matched_.insert(m.id);
    // The true mover over the longest horizon in 0.1 s steps: how long its motion stays smooth
    // (no velocity change above kJumpMps from one step to the next: a corner or a turn back).
    constexpr double kStepS = 0.1, kJumpMps = 0.5;
    const int steps = static_cast<int>(std::lround(PredictionScore::kHorizonsS.back() / kStepS));
    std::vector<Vec3> path{now[best]};
    for (int k = 1; k <= steps; ++k) {
      const std::vector<Vec3> at = truth_(m.stamp_s + k * kStepS);
      if (at.size() != now.size()) break;  // a truth that changed its movers: not comparable
      path.push_back(at[best]);
    }
    if (path.size() != static_cast<std::size_t>(steps) + 1) continue;
    double smooth_s = PredictionScore::kHorizonsS.back();
    for (int k = 1; k + 1 <= steps; ++k) {
      const Vec3 v0 = (path[k] - path[k - 1]) / kStepS, v1 = (path[k + 1] - path[k]) / kStepS;
      if (horizontalNorm(v1 - v0) > kJumpMps) {
        smooth_s = k * kStepS;
        break;
      }
    }
    for (std::size_t h = 0; h < error_m_.size(); ++h) {
      const double horizon = PredictionScore::kHorizonsS[h];
      const Vec3 real = path[static_cast<std::size_t>(std::lround(horizon / kStepS))] - now[best];
      const double error = horizontalNorm(m.centerAt(m.stamp_s + horizon) - m.center - real);
      error_m_[h].add(error);
      if (horizon <= smooth_s + 1e-9) steady_error_m_[h].add(error);
    }
  }
}

PredictionScore PredictionScorer::score() const {
  std::lock_guard<std::mutex> lock(mutex_);
  PredictionScore s;
  for (std::size_t h = 0; h < error_m_.size(); ++h) {
    s.error_m[h] = error_m_[h].get();
    s.steady_error_m[h] = steady_error_m_[h].get();
  }
  // A track matched at one time and a phantom at another counts as matched.
  s.matched_tracks = matched_.size();
  for (int id : phantom_) s.phantom_tracks += matched_.count(id) == 0;
  return s;
}

}  // namespace mavplan::executive
