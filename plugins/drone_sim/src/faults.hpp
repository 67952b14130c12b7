#pragma once
// The simulator's fault injection (FaultConfig): decides, on the sim thread, what of each
// odometry message and scan reaches the callbacks, when, and whether commands reach the vehicle.
#include <mavplan/drone.hpp>
#include <mavplan/sim/sim_drone.hpp>

#include <deque>
#include <random>

namespace mavplan::sim {

class FaultInjector {
 public:
  FaultInjector(const FaultConfig& config, std::uint64_t seed) : c_(config), rng_(seed) {}

  // Take-off ended at this simulated time: the faults' clock starts.
  void airborne(double t_s) {
    if (!(airborne_s_ >= 0)) airborne_s_ = t_s;
  }
  // Whether a command arriving at `t_s` reaches the vehicle.
  bool commandArrives(double t_s) const { return !inWindow(c_.command_loss_at_s, c_.command_loss_s, t_s); }

  // An odometry message taken at `t_s`: queued as the faults say (dropped, delayed, shifted).
  void odometry(const Odometry& o, double t_s);
  // A scan taken at `t_s`: queued as the faults say (dropped, delayed, emptied, polluted).
  void cloud(PointCloud scan, const Pose& sensor, double t_s);
  // Messages due by `t_s`, in order.
  std::vector<Odometry> dueOdometry(double t_s);
  std::vector<std::pair<PointCloud, Pose>> dueClouds(double t_s);

 private:
  bool inWindow(double at_s, double length_s, double t_s) const;
  FaultConfig c_;
  std::mt19937_64 rng_;
  double airborne_s_ = -1;
  std::deque<std::pair<double, Odometry>> odometry_;
  std::deque<std::pair<double, std::pair<PointCloud, Pose>>> clouds_;
};

}  // namespace mavplan::sim
