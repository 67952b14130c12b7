#pragma once
// How well the tracker predicts the movers, scored against a simulator's true motions
// (SimulationTruth::moverCentersAt). Each time the tracker publishes its movers, every track is
// matched to the nearest true mover at the track's stamp and its prediction 1, 2 and 3 s ahead
// is compared with where that mover really is then.
//
// The figure is the error of the predicted displacement, horizontal:
//   |(centerAt(t + h) - center(t)) - (truth(t + h) - truth(t))|
// not of the position: a track's centre is the centroid of the face the lidar sees, a fixed
// offset of up to a radius from the true centre that inflation_m already covers. The
// displacement error is the motion model's (velocity, turn rate) alone, which is what grows with
// the horizon and what the conflict check's slack has to absorb.
#include <mavplan/executive/motion_tracker.hpp>
#include <mavplan/stats.hpp>

#include <array>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <vector>

namespace mavplan::executive {

struct PredictionScore {
  static constexpr std::array<double, 3> kHorizonsS{1.0, 2.0, 3.0};
  std::array<Percentiles, 3> error_m;  // per horizon, over every scored (track, scan)
  // The same over the samples in which the true motion stayed smooth over the horizon (no step
  // in its velocity: the simulator's line movers turn back on the spot at their ends and its
  // zig-zags turn corners, which no motion model foresees): what a model can be asked to predict.
  std::array<Percentiles, 3> steady_error_m;
  std::size_t matched_tracks = 0;  // distinct track ids matched to a true mover
  std::size_t phantom_tracks = 0;  // distinct track ids with no true mover within the gate
};

class PredictionScorer {
 public:
  // True mover centres at clock time t (the simulator's motions are pure functions of time).
  using Truth = std::function<std::vector<Vec3>(double t_s)>;
  // `gate_m`: a track further than this (horizontally, beyond the mover's own radius already in
  // the track's) from every true centre is a phantom: a trunk edge or a wall seen as moving.
  explicit PredictionScorer(Truth truth, double gate_m = 1.5);
  // The tracker's movers after a scan. Thread-safe (the executive calls it from its cloud thread).
  void observe(const std::vector<MovingObstacle>& movers);
  PredictionScore score() const;

 private:
  Truth truth_;
  double gate_m_;
  mutable std::mutex mutex_;
  std::array<StreamingPercentiles, 3> error_m_, steady_error_m_;
  std::set<int> matched_, phantom_;
  std::map<int, double> last_stamp_;  // per track id: the stamp last scored
};

}  // namespace mavplan::executive
